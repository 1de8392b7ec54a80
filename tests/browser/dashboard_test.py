#!/usr/bin/env python3
"""The web dashboard in a real browser: headless Chromium against a real server.

Starts tapsim-server on a temporary database (gRPC and HTTP on 127.0.0.1, the
ports picked by the OS), submits two model-B sweeps over REST, lets one
tapsim-worker finish the first and start the second (long enough to stay
RUNNING for the whole test), then has Chromium load the runs page and the
finished run's page and checks their DOM through the page's test hooks
(web/app.js): one row per run, state filter honoured, one plotted point per
intensity of the finished run (the count cross-checked with the CLI's CSV),
a drawn packing. Saves screenshots of both pages under --out.

    tests/browser/dashboard_test.py --server-bin build/server/tapsim-server \
        --worker-bin build/worker/tapsim-worker --cli-bin build/client/tapsim --out build/browser

Exit 0 pass, 1 fail, 77 skipped (no chromium: CTest's SKIP_RETURN_CODE).
Python 3 standard library only.
"""
import argparse
import html.parser
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

SKIP = 77
OWNER = 'browser-test@localhost'  # sent as X-Tapsim-Owner
# Quiet, offline Chromium: no first-run work, no background connections (this
# machine's network is closed), a fresh profile per call.
CHROMIUM_FLAGS = [
    '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--disable-extensions', '--hide-scrollbars', '--mute-audio',
]
VIRTUAL_TIME_MS = 10000


class Failure(Exception):
    pass


T0 = time.monotonic()


def log(msg):
    print(f'dashboard_test [{time.monotonic() - T0:5.1f} s]: {msg}', flush=True)


# ---- processes ---------------------------------------------------------------

class Processes:
    """Every process the test starts, stopped by PID at the end."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.procs = []  # (name, Popen)

    def start(self, name, argv):
        out = open(os.path.join(self.tmp, f'{name}.log'), 'wb')
        p = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             start_new_session=True)
        out.close()
        self.procs.append((name, p))
        return p

    def stop(self, p, grace=15):
        if p.poll() is not None:
            return
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)

    def stop_all(self):
        # Workers first, so the server's drain has nothing to wait for.
        for _, p in reversed(self.procs):
            self.stop(p)

    def tail(self, name, lines=30):
        path = os.path.join(self.tmp, f'{name}.log')
        if not os.path.exists(path):
            return ''
        with open(path, 'rb') as f:
            return b'\n'.join(f.read().splitlines()[-lines:]).decode(errors='replace')


def wait_port_file(path, proc, name, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if proc.poll() is not None:
            raise Failure(f'{name} exited with {proc.returncode} before writing {path}')
        try:
            with open(path) as f:
                text = f.read().strip()
            if text:
                return int(text)
        except (FileNotFoundError, ValueError):
            pass
        time.sleep(0.1)
    raise Failure(f'{name} wrote no port to {path} in {timeout} s')


# ---- REST ----------------------------------------------------------------------

class Rest:
    def __init__(self, base):
        self.base = base

    def call(self, method, path, body=None, timeout=15):
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method)
        req.add_header('Accept', 'application/json')
        req.add_header('X-Tapsim-Owner', OWNER)
        if data is not None:
            req.add_header('Content-Type', 'application/json')
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                return r.status, r.read().decode(errors='replace')
        except urllib.error.HTTPError as e:
            return e.code, e.read().decode(errors='replace')

    def json(self, method, path, body=None):
        status, text = self.call(method, path, body)
        if status != 200:
            raise Failure(f'{method} {path}: HTTP {status}: {text[:500]}')
        return json.loads(text)

    def wait_healthy(self, timeout=30):
        deadline = time.time() + timeout
        while time.time() < deadline:
            try:
                if self.call('GET', '/healthz', timeout=2)[0] == 200:
                    return
            except OSError:
                pass
            time.sleep(0.2)
        raise Failure(f'GET /healthz did not answer 200 in {timeout} s')

    def wait_run(self, name, ok, what, timeout):
        deadline = time.time() + timeout
        run = {}
        while time.time() < deadline:
            run = self.json('GET', f'/v1/{name}')
            if run.get('state') in ('FAILED', 'CANCELLED'):
                raise Failure(f'{name} is {run["state"]}: {run.get("error", "")}')
            if ok(run):
                return run
            time.sleep(0.2)
        raise Failure(f'{name} not {what} after {timeout} s (state {run.get("state")})')


def sweep(label, particles, width, intensities, equilibrate, average, every, seed):
    return {
        'spec': {
            'model': 'B', 'dim': 2, 'particles': particles, 'width': width, 'boundary': 'WALLS',
            'intensityKind': 'EPSILON', 'intensities': intensities, 'equilibrate': equilibrate,
            'average': average, 'every': every, 'seed': str(seed), 'protocol': 'INDEPENDENT',
            'label': label, 'tags': ['browser-test'],
        },
        'force': True,
    }


# ---- Chromium and the DOM ----------------------------------------------------------

def chromium_run(chromium, tmp, args, timeout=120):
    profile = tempfile.mkdtemp(prefix='chromium-', dir=tmp)
    argv = [chromium, *CHROMIUM_FLAGS, f'--user-data-dir={profile}',
            f'--virtual-time-budget={VIRTUAL_TIME_MS}', *args]
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # its own session: Chromium and its helpers
        p.communicate()
        raise Failure(f'chromium did not finish in {timeout} s: {" ".join(args)}')
    if p.returncode != 0:
        raise Failure(f'chromium exited {p.returncode}: {err.decode(errors="replace")[-2000:]}')
    return out.decode(errors='replace')


class Dom(html.parser.HTMLParser):
    """What the checks read: the body, elements by id, runs-table rows."""

    def __init__(self, text):
        super().__init__()
        self.body = {}
        self.by_id = {}
        self.rows = []
        self.downloads = []  # hrefs of the links in <ul id="downloads">
        self._in_downloads = False
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == 'body':
            self.body = a
        if 'id' in a:
            self.by_id[a['id']] = a
        if tag == 'tr' and 'data-run' in a:
            self.rows.append(a)
        if tag == 'ul' and a.get('id') == 'downloads':
            self._in_downloads = True
        if tag == 'a' and self._in_downloads and a.get('href'):
            self.downloads.append(a['href'])

    def handle_endtag(self, tag):
        if tag == 'ul':
            self._in_downloads = False

    def attr(self, id_, name):
        if id_ not in self.by_id:
            raise Failure(f'no element #{id_} in the page')
        return self.by_id[id_].get(name)


class Checks:
    def __init__(self):
        self.passed = 0

    def eq(self, what, got, want):
        if got != want:
            raise Failure(f'{what}: got {got!r}, want {want!r}')
        self.passed += 1
        log(f'ok: {what} = {got!r}')

    def true(self, what, cond, detail=''):
        if not cond:
            raise Failure(f'{what}{": " + detail if detail else ""}')
        self.passed += 1
        log(f'ok: {what}')


def check_png(path, checks):
    with open(path, 'rb') as f:
        head = f.read(8)
    checks.true(f'{path} is a PNG', head == b'\x89PNG\r\n\x1a\n' and os.path.getsize(path) > 10000)


# ---- the test ------------------------------------------------------------------------

def run_test(a, tmp, procs, chromium):
    checks = Checks()
    grpc_file, http_file = os.path.join(tmp, 'grpc.port'), os.path.join(tmp, 'http.port')
    server = procs.start('server', [
        a.server_bin, '--db', os.path.join(tmp, 'tapsim.db'),
        '--listen', '127.0.0.1:0', '--port-file', grpc_file,
        '--http', '127.0.0.1:0', '--http-port-file', http_file, '--no-auth'])
    grpc_port = wait_port_file(grpc_file, server, 'tapsim-server')
    http_port = wait_port_file(http_file, server, 'tapsim-server')
    base = f'http://127.0.0.1:{http_port}'
    rest = Rest(base)
    rest.wait_healthy()
    log(f'server: gRPC 127.0.0.1:{grpc_port}, HTTP {base}')

    # One worker slot: it finishes the short sweep, then leases the long one,
    # which then stays RUNNING until the test stops the worker.
    procs.start('worker', [a.worker_bin, '--server', f'127.0.0.1:{grpc_port}', '--slots', '1'])
    eps = [0.2, 0.5, 1, 2, 3]
    done = rest.json('POST', '/v1/runs', sweep('browser test: finished', 60, 13.4, eps, 5, 20, 1, 11))['run']
    done = rest.wait_run(done['name'], lambda r: r.get('state') == 'SUCCEEDED', 'SUCCEEDED', 180)
    log(f'{done["name"]} SUCCEEDED')
    live = rest.json('POST', '/v1/runs',
                     sweep('browser test: running', 200, 20, [1.0], 0, 1_000_000, 1000, 12))['run']
    live = rest.wait_run(live['name'], lambda r: r.get('state') == 'RUNNING' and int(r.get('tapsDone', '0')) > 0,
                         'RUNNING with progress', 120)
    log(f'{live["name"]} RUNNING')

    # The number of intensity points, from an independent reader: the CLI over gRPC.
    csv = subprocess.run([a.cli_bin, 'results', done['name'], '--format', 'csv',
                          '--server', f'127.0.0.1:{grpc_port}'],
                         capture_output=True, text=True, timeout=60)
    if csv.returncode != 0:
        raise Failure(f'tapsim results exited {csv.returncode}: {csv.stderr}')
    rows = [r for r in csv.stdout.splitlines() if r and not r.startswith('point,')]
    checks.eq('points in the CLI CSV', len(rows), len(eps))

    # The runs table.
    dom = Dom(chromium_run(chromium, tmp, ['--dump-dom', f'{base}/#/']))
    checks.eq('runs page ready', dom.body.get('data-ready'), '1')
    names = [r['data-run'] for r in dom.rows]
    checks.eq('runs-table rows', sorted(names), sorted([done['name'], live['name']]))
    states = {r['data-run']: r.get('data-state') for r in dom.rows}
    checks.eq('state of the finished run', states[done['name']], 'SUCCEEDED')
    checks.eq('state of the running run', states[live['name']], 'RUNNING')

    dom = Dom(chromium_run(chromium, tmp, ['--dump-dom', f'{base}/#/?state=RUNNING']))
    checks.eq('rows with filter state=RUNNING', [r['data-run'] for r in dom.rows], [live['name']])

    # The finished run's page.
    page = f'{base}/#/runs/{done["name"].split("/")[-1]}'
    page_html = chromium_run(chromium, tmp, ["--dump-dom", page])
    dom = Dom(page_html)
    checks.eq('run page ready', dom.body.get('data-ready'), '1')
    checks.eq('points of the phi(epsilon) plot', dom.attr('phi-plot', 'data-points'), str(len(rows)))
    checks.eq('points of the arches plot', dom.attr('arches-plot', 'data-points'), str(len(eps)))
    checks.eq('points of the phi(tap) plot', dom.attr('tap-plot', 'data-points'), '20')
    # n(s) of the point the page opens on (the one with most arches per tap):
    # one plotted point per arch size the server counted there.
    summaries = rest.json('GET', f'/v1/runs/{done["name"].split("/")[-1]}/points').get('summaries', [])
    shown = None
    for p in sorted(summaries, key=lambda p: int(p.get('point', 0))):
        if shown is None or float(p['arches'].get('mean', 0)) > float(shown['arches'].get('mean', 0)):
            shown = p
    checks.true('a point with arches', shown is not None and shown.get('archSizeDistribution'), str(shown)[:200])
    checks.eq('points of the n(s) plot', dom.attr('sizes-plot', 'data-points'),
              str(len(shown.get('archSizeDistribution', {})) if shown else 0))
    checks.eq('particles in the packing picture', dom.attr('packing', 'data-particles'), '60')
    # Issue 21: with no cursor over it, a legend shows each series' last
    # plotted value (the point of largest epsilon), not "-"; times carry
    # their zone.
    at = page_html.find('id="phi-plot"')
    legend = re.findall(r'class="u-value"[^>]*>([^<]*)<', page_html[at:])[:3]
    last = max(summaries, key=lambda p: float(p['epsilon'].get('mean', 0)))
    checks.true('phi-plot legend: epsilon and phi of the last point',
                len(legend) == 3 and abs(float(legend[0]) - float(last['epsilon']['mean'])) < 1e-3 and
                abs(float(legend[1]) - float(last['phi']['mean'])) < 1e-4, f'{legend} vs {last.get("phi")}')
    checks.true('run page times carry their zone',
                re.search(r'\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC([+-]\d\d:\d\d)?<', page_html) is not None,
                re.sub(r"\s+", " ", page_html[page_html.find("Created"):][:300]))
    checks.eq('taps done on the progress bar', dom.attr('run-progress', 'data-taps-done'),
              str(int(done.get('tapsTotal', '0'))))

    # Every download link answers, and the CSV and XYZ ones with their formats.
    checks.true('download links on the run page', len(dom.downloads) >= 7, str(dom.downloads))
    for href in dom.downloads:
        status, text = rest.call('GET', href)
        checks.eq(f'GET {href}', status, 200)
        if 'format=csv' in href:
            checks.true(f'{href} is CSV', text.startswith('point,'), text[:80])
        if '/packings/' in href:
            checks.true(f'{href} is extended XYZ', text.split('\n', 1)[0].strip() == '60', text[:80])

    os.makedirs(a.out, exist_ok=True)
    shot = os.path.join(a.out, 'dashboard.png')
    chromium_run(chromium, tmp, [f'--screenshot={shot}', '--window-size=1280,2200', page])
    check_png(shot, checks)
    runs_shot = os.path.join(a.out, 'dashboard-runs.png')
    chromium_run(chromium, tmp, [f'--screenshot={runs_shot}', '--window-size=1280,600', f'{base}/#/'])
    check_png(runs_shot, checks)
    log(f'screenshots: {shot}, {runs_shot}')

    # Issue 15: the pages above ran under the server's Content-Security-Policy
    # (no inline script); and a server that needs tokens makes the dashboard
    # ask for one (a 401 shows the sign-in form).
    with urllib.request.urlopen(base + '/', timeout=15) as r:
        csp = r.headers.get('Content-Security-Policy', '')
    checks.true("the dashboard is served with CSP default-src 'self'",
                "default-src 'self'" in csp and 'unsafe-inline' not in csp, csp)
    auth_file, auth_http = os.path.join(tmp, 'auth.port'), os.path.join(tmp, 'auth.http')
    auth_server = procs.start('server-auth', [
        a.server_bin, '--db', os.path.join(tmp, 'auth.db'),
        '--listen', '127.0.0.1:0', '--port-file', auth_file,
        '--http', '127.0.0.1:0', '--http-port-file', auth_http])
    wait_port_file(auth_file, auth_server, 'tapsim-server (tokens)')
    auth_base = f'http://127.0.0.1:{wait_port_file(auth_http, auth_server, "tapsim-server (tokens)")}'
    Rest(auth_base).wait_healthy()
    dom = Dom(chromium_run(chromium, tmp, ['--dump-dom', f'{auth_base}/#/']))
    checks.eq('runs page ready without a token', dom.body.get('data-ready'), '1')
    checks.true('the sign-in form is shown on a 401', 'hidden' not in dom.by_id.get('signin', {'hidden': ''}),
                str(dom.by_id.get('signin')))
    checks.eq('no runs listed without a token', dom.rows, [])
    procs.stop(auth_server)
    return checks.passed


def run_browser_test(a, binaries, test, prefix):
    """Runs test(a, tmp, procs, chromium) -> checks passed in a new temporary
    folder, stopping every process it started: exit 0 pass, 1 fail, 77 skip
    (no chromium). Shared by the browser tests."""
    if not a.chromium or not os.access(a.chromium, os.X_OK):
        print('SKIPPED: chromium not installed (apt-get install chromium)', flush=True)
        return SKIP
    for b in binaries:
        if not os.access(b, os.X_OK):
            log(f'FAILED: {b} is not an executable')
            return 1
    tmp = tempfile.mkdtemp(prefix=prefix)
    procs = Processes(tmp)
    try:
        passed = test(a, tmp, procs, a.chromium)
        log(f'PASSED ({passed} checks)')
        print(f'{passed} passed, 0 failed', flush=True)
        return 0
    except (Failure, OSError, subprocess.SubprocessError, KeyError, ValueError) as e:
        log(f'FAILED: {e}')
        for name, _ in procs.procs:
            log(f'--- last lines of {name}.log ---\n{procs.tail(name)}')
        print('0 passed, 1 failed', flush=True)
        return 1
    finally:
        procs.stop_all()
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--server-bin', required=True)
    ap.add_argument('--worker-bin', required=True)
    ap.add_argument('--cli-bin', required=True)
    ap.add_argument('--out', required=True, help='folder for the screenshots')
    ap.add_argument('--chromium', default=shutil.which('chromium') or '',
                    help='the browser (default: chromium on PATH)')
    a = ap.parse_args()
    return run_browser_test(a, (a.server_bin, a.worker_bin, a.cli_bin), run_test,
                            'tapsim-browser-')


if __name__ == '__main__':
    sys.exit(main())
