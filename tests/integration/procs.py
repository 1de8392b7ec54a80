"""Helpers of the Python integration drivers (tls_test.py, grpc_client_test.py).

Every process a driver starts is a child it tracks by PID and stops with
SIGTERM (SIGKILL after a grace period), never by name; everything runs on
127.0.0.1 with ports the OS picks, in a temporary directory.
"""
import os
import signal
import subprocess
import sys
import tempfile
import time

SKIP = 77


class Failure(Exception):
    pass


T0 = time.monotonic()


def log(name, msg):
    print(f'{name} [{time.monotonic() - T0:5.1f} s]: {msg}', flush=True)


class Checks:
    def __init__(self, name):
        self.name = name
        self.passed = 0

    def true(self, what, cond, detail=''):
        if not cond:
            raise Failure(f'{what}{": " + detail if detail else ""}')
        self.passed += 1
        log(self.name, f'ok: {what}')

    def eq(self, what, got, want, detail=''):
        self.true(what, got == want, f'got {got!r}, want {want!r}' + (f'\n{detail}' if detail else ''))


class Procs:
    """The background processes of one test (servers, workers)."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.procs = []  # (name, Popen)

    def start(self, name, argv):
        out = open(os.path.join(self.tmp, f'{name}.log'), 'wb')
        p = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                             stdin=subprocess.DEVNULL)
        out.close()
        self.procs.append((name, p))
        return p

    @staticmethod
    def stop(p, grace=30):
        """SIGTERM, then SIGKILL after `grace` s; the exit code."""
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)
        return p.returncode

    def stop_all(self):
        for _, p in reversed(self.procs):  # workers before their server
            self.stop(p, grace=10)

    def tail(self, name, lines=30):
        path = os.path.join(self.tmp, f'{name}.log')
        if not os.path.exists(path):
            return ''
        with open(path, 'rb') as f:
            return b'\n'.join(f.read().splitlines()[-lines:]).decode(errors='replace')

    def tails(self):
        return '\n'.join(f'--- last lines of {name}.log ---\n{self.tail(name)}'
                         for name, _ in self.procs)


def run(argv, timeout=120, env=None):
    """Runs argv to its end; its CompletedProcess (text)."""
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, env=env)


def wait_port_file(path, proc, what, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if proc.poll() is not None:
            raise Failure(f'{what} exited with {proc.returncode} before writing {path}')
        try:
            with open(path) as f:
                text = f.read().strip()
            if text:
                return int(text)
        except (FileNotFoundError, ValueError):
            pass
        time.sleep(0.1)
    raise Failure(f'{what} wrote no port to {path} in {timeout} s')


def make_token(server_bin, db, user, role, path):
    """`tapsim-server token create`; the token (its last line), also written to `path`."""
    r = run([server_bin, 'token', 'create', '--db', db, '--user', user, '--role', role])
    if r.returncode != 0:
        raise Failure(f'token create {user} {role}: exit {r.returncode}: {r.stderr}')
    token = r.stdout.strip().splitlines()[-1]
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, 'w') as f:
        f.write(token + '\n')
    return token


def run_checks(name, test, args, binaries, extra_errors=(), tmp_mode=None):
    """Runs test(args, tmp, procs) -> checks passed (None: skipped) in a new
    temporary folder (mode tmp_mode if given), stopping every process it
    started; exit 0 pass, 1 fail, 77 skip. `binaries` must be executables;
    `extra_errors` are exception types that fail the test like Failure."""
    for b in binaries:
        if not os.access(b, os.X_OK):
            log(name, f'FAILED: {b} is not an executable')
            return 1
    tmp = tempfile.mkdtemp(prefix=f'tapsim-{name}-')
    if tmp_mode is not None:
        os.chmod(tmp, tmp_mode)
    procs = Procs(tmp)
    errors = (Failure, OSError, subprocess.SubprocessError, KeyError, ValueError,
              IndexError) + tuple(extra_errors)
    try:
        passed = test(args, tmp, procs)
        if passed is None:
            return SKIP
        log(name, f'PASSED ({passed} checks)')
        print(f'{passed} passed, 0 failed', flush=True)
        return 0
    except errors as e:
        log(name, f'FAILED: {e}')
        log(name, procs.tails())
        print('0 passed, 1 failed', flush=True)
        return 1
    finally:
        procs.stop_all()
        if not os.environ.get('TAPSIM_KEEP_TMP'):
            subprocess.run(['rm', '-rf', tmp])
        else:
            log(name, f'kept {tmp}')


def main_of(name, test, parser):
    """Runs test(args, tmp, procs) -> checks passed; exit 0 pass, 1 fail, 77 skip."""
    args = parser.parse_args()
    return run_checks(name, test, args, (args.server_bin, args.worker_bin, args.cli_bin))


def add_binary_args(parser):
    parser.add_argument('--server-bin', required=True)
    parser.add_argument('--worker-bin', required=True)
    parser.add_argument('--cli-bin', required=True)
    parser.add_argument('--example', required=True, help='examples/grpc_client.py')
    parser.add_argument('--stubs', required=True, help='the generated Python stubs folder')


def grpc_python_missing(stubs):
    """Why this interpreter cannot run the gRPC example ('' when it can)."""
    try:
        import grpc  # noqa: F401
        import google.protobuf  # noqa: F401
    except ImportError as e:
        return f'{sys.executable} lacks grpc ({e}; apt-get install python3-grpcio)'
    if not os.path.exists(os.path.join(stubs, 'tapsim', 'v1', 'tapsim_pb2_grpc.py')):
        return f'no stubs in {stubs} (build the target tapsim_python_stubs)'
    return ''
