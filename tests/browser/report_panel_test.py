#!/usr/bin/env python3
"""Issue 20 in a real browser: the dashboard's links to reports and its paper panel.

Starts tapsim-server with --reports-dir on a copy of the fixture report
tests/fixtures/reports/demo (gRPC and HTTP on 127.0.0.1, OS-chosen ports, a
temporary database, no worker: the runs stay queued, and the one whose page is
loaded is cancelled, so the page opens no live stream), submits through the real
CLI a run tagged as `tapsim reproduce` tags its runs (report:demo, fig2, fig5)
and one untagged run, then has headless Chromium load:

- the runs table: the tagged run's row links to /reports/demo/index.html, the
  untagged one links nowhere, and the tag filter report:demo keeps the one;
- the tagged run's page: a paper panel per figure (fig2, fig5) with the
  caption from paper_values.json, the paper's 0.785 beside the fixture's
  ours 0.7791 for b-plateau, the verdict, and the report's other runs
  behind Fig. 2, linked, each checked against this server's run of that
  name by its spec hash (the same sweep, another one, or none);
- the same run on a server without --reports-dir: the paper's values alone,
  and the page says the report is not on this server;
- the report page itself, under its own policy (inline style, data: image).

    tests/browser/report_panel_test.py --server-bin build/server/tapsim-server \\
        --cli-bin build/client/tapsim --fixture tests/fixtures/reports/demo --out build/browser

Exit 0 pass, 1 fail, 77 skipped (no chromium). Python 3 standard library only;
the process, REST and Chromium helpers are dashboard_test.py's.
"""
import argparse
import html.parser
import json
import os
import shutil
import subprocess
import sys
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dashboard_test import (Checks, Failure, Rest, check_png, run_browser_test,  # noqa: E402
                            chromium_run, log, wait_port_file)

TAGS = ['report:demo', 'fig2', 'fig5']
LABEL = 'tapsim reproduce (quick): model B, Figs. 2, 5'


class PanelDom(html.parser.HTMLParser):
    """What the checks read: elements by id, runs-table rows and their links,
    paper panels, quoted rows, links to other runs, and the page's text."""

    def __init__(self, text):
        super().__init__()
        self.body = {}
        self.by_id = {}
        self.rows = {}          # data-run -> [hrefs of report links in the row]
        self.panels = {}        # data-figure -> attrs
        self.quoted = {}        # (figure, data-quoted) -> attrs
        self.other_runs = {}    # figure -> [(data-other-run, href)]
        self.text = []
        self._row = None
        self._panel = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == 'body':
            self.body = a
        if 'id' in a:
            self.by_id[a['id']] = a
        if tag == 'tr' and 'data-run' in a:
            self._row = a['data-run']
            self.rows[self._row] = []
        if tag == 'a' and self._row and 'report-link' in a.get('class', ''):
            self.rows[self._row].append(a.get('href'))
        if tag == 'section' and 'data-figure' in a:
            self._panel = a['data-figure']
            self.panels[self._panel] = a
            self.other_runs[self._panel] = []
        if tag == 'tr' and 'data-quoted' in a and self._panel:
            self.quoted[(self._panel, a['data-quoted'])] = a
        if 'data-other-run' in a and self._panel:
            self.other_runs[self._panel].append(
                (a['data-other-run'], a.get('href') if tag == 'a' else None, a.get('data-here')))

    def handle_endtag(self, tag):
        if tag == 'tr':
            self._row = None
        if tag == 'section':
            self._panel = None

    def handle_data(self, data):
        self.text.append(data)

    def all_text(self):
        return ' '.join(' '.join(self.text).split())


def start_server(a, procs, tmp, name, reports_dir):
    grpc_file, http_file = os.path.join(tmp, f'{name}.grpc'), os.path.join(tmp, f'{name}.http')
    argv = [a.server_bin, '--db', os.path.join(tmp, f'{name}.db'),
            '--listen', '127.0.0.1:0', '--port-file', grpc_file,
            '--http', '127.0.0.1:0', '--http-port-file', http_file, '--no-auth']
    if reports_dir:
        argv += ['--reports-dir', reports_dir]
    server = procs.start(name, argv)
    grpc_port = wait_port_file(grpc_file, server, name)
    base = f'http://127.0.0.1:{wait_port_file(http_file, server, name)}'
    Rest(base).wait_healthy()
    log(f'{name}: gRPC 127.0.0.1:{grpc_port}, HTTP {base}')
    return server, f'127.0.0.1:{grpc_port}', base


def submit(a, grpc, seed, tags, label):
    argv = [a.cli_bin, 'submit', '--server', grpc, '--model', 'B', '--dim', '2',
            '--particles', '20', '--width', '6', '--eps', '0.5,2', '--equilibrate', '1',
            '--average', '2', '--seed', str(seed), '--label', label]
    for t in tags:
        argv += ['--tag', t]
    p = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        raise Failure(f'tapsim submit exited {p.returncode}: {p.stderr}')
    name = p.stdout.strip().splitlines()[-1].strip()
    if not name.startswith('runs/'):
        raise Failure(f'tapsim submit printed {p.stdout!r}, not a run name')
    return name


def cancel(a, grpc, run):
    """A final run: its page opens no live stream (an open one never lets
    headless Chromium's virtual time run out)."""
    p = subprocess.run([a.cli_bin, 'cancel', run, '--server', grpc], capture_output=True,
                       text=True, timeout=60)
    if p.returncode != 0:
        raise Failure(f'tapsim cancel {run} exited {p.returncode}: {p.stderr}')


def run_test(a, tmp, procs, chromium):
    checks = Checks()
    reports = os.path.join(tmp, 'reports')
    os.makedirs(reports)
    shutil.copytree(a.fixture, os.path.join(reports, 'demo'))

    server, grpc, base = start_server(a, procs, tmp, 'server', reports)
    tagged = submit(a, grpc, 1, TAGS, LABEL)
    plain = submit(a, grpc, 2, ['browser-test'], 'not a reproduce run')
    third = submit(a, grpc, 3, ['browser-test'], 'another sweep')
    cancel(a, grpc, tagged)
    # The fixture's report.json names runs/1 as model B's run of Figs. 2, 4, 5,
    # and runs/2 to runs/4 behind Fig. 2: runs/1 and runs/2 get the spec
    # hashes of this server's runs of those names (the report's runs), runs/3
    # keeps one of another sweep, and runs/4 this server has not.
    checks.eq('the runs are the ones the fixture names', [tagged, plain, third],
              ['runs/1', 'runs/2', 'runs/3'])
    rest = Rest(base)
    path = os.path.join(reports, 'demo', 'report.json')
    with open(path) as f:
        report = json.load(f)
    for r in report['runs']:
        if r['run'] in (tagged, plain):
            r['spec_hash'] = rest.json('GET', f'/v1/{r["run"]}')['specHash']
    with open(path, 'w') as f:
        json.dump(report, f)

    # The runs table: the link to the report, and the tag filter.
    dom = PanelDom(chromium_run(chromium, tmp, ['--dump-dom', f'{base}/#/']))
    checks.eq('runs page ready', dom.body.get('data-ready'), '1')
    checks.eq('rows', sorted(dom.rows), sorted([tagged, plain, third]))
    checks.eq('report link of the tagged run', dom.rows[tagged], ['/reports/demo/index.html'])
    checks.eq('no report link for the untagged run', dom.rows[plain], [])
    dom = PanelDom(chromium_run(chromium, tmp, ['--dump-dom', f'{base}/#/?tag=report:demo']))
    checks.eq('rows with the tag filter report:demo', sorted(dom.rows), [tagged])

    # The run page: a panel per figure, the paper's value beside ours.
    page = f'{base}/#/runs/{tagged.split("/")[-1]}'
    dom = PanelDom(chromium_run(chromium, tmp, ['--dump-dom', page]))
    checks.eq('run page ready', dom.body.get('data-ready'), '1')
    card = dom.by_id.get('paper-card', {})
    checks.true('the paper card is shown', 'hidden' not in card, str(card))
    checks.eq('figures of the paper card', card.get('data-figures'), 'fig2,fig5')
    checks.eq('panels', sorted(dom.panels), ['fig2', 'fig5'])
    checks.eq('fig2 panel: the report is shown', dom.panels['fig2'].get('data-report'), 'shown')
    row = dom.quoted.get(('fig2', 'b-plateau'), {})
    checks.eq("b-plateau: the paper's value", row.get('data-paper'), '0.785')
    checks.eq('b-plateau: ours, from the report', row.get('data-ours'), '0.7791')
    checks.eq("b-plateau-half: ours", dom.quoted.get(('fig2', 'b-plateau-half'), {}).get('data-ours'), '0.8087')
    checks.eq('fig5 arch sizes: the paper\'s range',
              dom.quoted.get(('fig5', 'arch-size-2d'), {}).get('data-paper'), '2 to 3')
    text = dom.all_text()
    checks.true("fig2's caption from paper_values.json",
                'Steady state packing fraction phi of disks as a function of tapping intensity' in text)
    checks.true("fig2: what the paper says", "plateau at large epsilon is phi ~ 0.785" in text)
    checks.true('the disagreeing row shows its verdict and why',
                'disagree' in text and 'quick scale: beds too small (fixture)' in text)
    checks.eq('other runs behind Fig. 2 (link, and how this server knows them)', dom.other_runs['fig2'],
              [('runs/2', '#/runs/2', 'same'), ('runs/3', '#/runs/3', 'other'), ('runs/4', None, 'absent')])
    checks.eq('other runs behind Fig. 5', dom.other_runs['fig5'], [('runs/2', '#/runs/2', 'same')])
    checks.true('runs/4 is said to be not on this server', 'runs/4 (model B, paper-B) – not on this server' in text)
    checks.true('this run is the report\'s own: no warning about it',
                'not among the report' not in text and 'another spec hash' not in text)
    os.makedirs(a.out, exist_ok=True)
    shot = os.path.join(a.out, 'report-panel.png')
    chromium_run(chromium, tmp, [f'--screenshot={shot}', '--window-size=1280,2600', page])
    check_png(shot, checks)

    # The report page itself renders under its own policy.
    with urllib.request.urlopen(base + '/reports/demo/index.html', timeout=15) as r:
        csp = r.headers.get('Content-Security-Policy', '')
        checks.eq('report page type', r.headers.get('Content-Type'), 'text/html; charset=utf-8')
    checks.true("the report page's policy: inline style and data: images, no script",
                "style-src 'unsafe-inline'" in csp and 'img-src data:' in csp and 'script' not in csp, csp)
    report_shot = os.path.join(a.out, 'report-page.png')
    chromium_run(chromium, tmp, [f'--screenshot={report_shot}', '--window-size=900,500',
                                 base + '/reports/demo/index.html'])
    checks.true(f'{report_shot} is a PNG', open(report_shot, 'rb').read(8) == b'\x89PNG\r\n\x1a\n')
    procs.stop(server)

    # A server that does not serve the report: the paper's values alone.
    bare, bare_grpc, bare_base = start_server(a, procs, tmp, 'server-bare', None)
    bare_run = submit(a, bare_grpc, 1, TAGS, LABEL)
    cancel(a, bare_grpc, bare_run)
    dom = PanelDom(chromium_run(chromium, tmp, ['--dump-dom', f'{bare_base}/#/runs/{bare_run.split("/")[-1]}']))
    checks.eq('run page ready (no reports)', dom.body.get('data-ready'), '1')
    checks.eq('fig2 panel: the report is missing', dom.panels.get('fig2', {}).get('data-report'), 'missing')
    row = dom.quoted.get(('fig2', 'b-plateau'), {})
    checks.eq("b-plateau: the paper's value alone", (row.get('data-paper'), row.get('data-ours')), ('0.785', ''))
    checks.true('the page says the report is not on this server',
                'The report demo is not on this server' in dom.all_text())
    checks.eq('no other runs without the report', dom.other_runs.get('fig2'), [])
    procs.stop(bare)
    return checks.passed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--server-bin', required=True)
    ap.add_argument('--cli-bin', required=True)
    ap.add_argument('--fixture', required=True, help='the fixture report folder (demo/)')
    ap.add_argument('--out', required=True, help='folder for the screenshots')
    ap.add_argument('--chromium', default=shutil.which('chromium') or '',
                    help='the browser (default: chromium on PATH)')
    a = ap.parse_args()
    return run_browser_test(a, (a.server_bin, a.cli_bin), run_test, 'tapsim-report-panel-')


if __name__ == '__main__':
    sys.exit(main())
