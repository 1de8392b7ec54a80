#!/usr/bin/env python3
"""The durations on the command lines of tapsim-worker, tapsim-server and
tapsim-autoscale (util/duration.h): a bad one exits 2 with a message naming
the flag and the form expected; --give-up-after ends a worker whose server
never answers with exit 3 and says why. And --reports-dir (issue 20): without
--http, or naming no directory, tapsim-server exits 2 naming the flag.

    tests/deploy/flags_test.py --server-bin ... --worker-bin ... --autoscale-bin ...
"""
import argparse
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time


def run(argv, timeout=30):
    env = dict(os.environ)
    env.pop('TAPSIM_TOKEN', None)
    env.pop('TAPSIM_SERVER', None)
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, env=env)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--server-bin', required=True)
    p.add_argument('--worker-bin', required=True)
    p.add_argument('--autoscale-bin', required=True)
    a = p.parse_args()
    tmp = tempfile.mkdtemp(prefix='flags_test-')
    try:
        return check(a, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def check(a, tmp):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(('127.0.0.1', 0))
        dead = f'127.0.0.1:{s.getsockname()[1]}'
    cases = [
        ([a.worker_bin, '--exit-when-idle', '10x'], '--exit-when-idle', '30s, 10m, 2h'),
        ([a.worker_bin, '--exit-when-idle', '30'], '--exit-when-idle', 'no unit'),
        ([a.worker_bin, '--give-up-after', '0s'], '--give-up-after', 'longer than 0s'),
        ([a.worker_bin, '--give-up-after', '-5m'], '--give-up-after', '30s, 10m, 2h'),
        ([a.server_bin, '--no-auth', '--backup-every', '1.5h'], '--backup-every', '30s, 10m'),
        ([a.autoscale_bin, '--job-script', '/dev/null', '--poll', 'soon'], '--poll', '30s, 10m'),
        ([a.server_bin, '--no-auth', '--reports-dir', tmp], '--reports-dir', 'give both'),
        ([a.server_bin, '--no-auth', '--db', os.path.join(tmp, 'lab.db'), '--listen', '127.0.0.1:0',
          '--http', '127.0.0.1:0', '--reports-dir', os.path.join(tmp, 'nothing-here')],
         '--reports-dir', 'not a directory'),
    ]
    passed = 0
    for argv, flag, words in cases:
        r = run(argv)
        if r.returncode != 2 or flag not in r.stderr or words not in r.stderr:
            print(f'flags_test: FAILED: {" ".join(argv[1:])}: exit {r.returncode}, '
                  f'stderr {r.stderr!r}\n0 passed, 1 failed')
            return 1
        passed += 1
        print(f'flags_test: ok: {" ".join(argv[1:])} -> exit 2: {r.stderr.strip()}')
    start = time.time()
    r = run([a.worker_bin, '--server', dead, '--give-up-after', '2s', '--max-backoff', '0.5'])
    took = time.time() - start
    if r.returncode != 3 or 'gave up' not in r.stderr or not 2 <= took < 20:
        print(f'flags_test: FAILED: --give-up-after 2s on a dead server: exit {r.returncode} '
              f'after {took:.1f} s\n{r.stderr}\n0 passed, 1 failed')
        return 1
    passed += 1
    print(f'flags_test: ok: --give-up-after 2s on a dead server: exit 3 after {took:.1f} s')
    print(f'flags_test: PASSED\n{passed} passed, 0 failed')
    return 0


if __name__ == '__main__':
    sys.exit(main())
