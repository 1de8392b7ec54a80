#!/usr/bin/env python3
"""examples/grpc_client.py against a real server (issue 15, "Tests").

Starts tapsim-server on 127.0.0.1 (an OS-chosen port, a temporary database,
tokens required) and one tapsim-worker with a worker token, runs the example
with a submitter's token file, and checks what it prints: the run succeeded,
one row per intensity point, and phi as the CLI reads it from the same run.
Without a token the example is refused (UNAUTHENTICATED), with the worker's
token too (PERMISSION_DENIED). Everything is stopped by PID.

    tests/integration/grpc_client_test.py --server-bin build/server/tapsim-server \\
        --worker-bin build/worker/tapsim-worker --cli-bin build/client/tapsim \\
        --example examples/grpc_client.py --stubs build/examples/python

Exit 0 pass, 1 fail, 77 skipped (no python3-grpcio or no stubs).
"""
import argparse
import csv
import io
import os
import sys

import procs
from procs import Checks, Failure, log

NAME = 'grpc_client_test'


def example(args, address, *extra, timeout=180):
    return procs.run([sys.executable, args.example, '--stubs', args.stubs, '--server', address,
                      '--particles', '40', '--eps', '0.5,2', '--equilibrate', '2',
                      '--average', '6', *extra], timeout=timeout,
                     env={k: v for k, v in os.environ.items() if k != 'TAPSIM_TOKEN'})


def test(args, tmp, ps):
    missing = procs.grpc_python_missing(args.stubs)
    if missing:
        print(f'SKIPPED: {missing}', flush=True)
        return None
    checks = Checks(NAME)
    db = os.path.join(tmp, 'lab.db')
    user_token = os.path.join(tmp, 'ada.token')
    worker_token = os.path.join(tmp, 'node1.token')
    procs.make_token(args.server_bin, db, 'ada', 'submitter', user_token)
    procs.make_token(args.server_bin, db, 'node1', 'worker', worker_token)
    port_file = os.path.join(tmp, 'port')
    server = ps.start('server', [args.server_bin, '--db', db, '--listen', '127.0.0.1:0',
                                 '--port-file', port_file])
    address = f'127.0.0.1:{procs.wait_port_file(port_file, server, "tapsim-server")}'
    worker = ps.start('worker', [args.worker_bin, '--server', address, '--slots', '1',
                                 '--id', 'w1', '--token-file', worker_token])
    log(NAME, f'server on {address}')

    r = example(args, address, '--token-file', user_token)
    checks.eq('example exit status', r.returncode, 0, r.stdout + r.stderr)
    checks.true('the run succeeded', 'runs/1: SUCCEEDED' in r.stderr, r.stderr[-1000:])
    lines = r.stdout.strip().splitlines()
    checks.true('a header line', lines and lines[0].split()[:3] == ['point', 'epsilon', 'phi'],
                r.stdout)
    rows = [line.split() for line in lines[1:]]
    checks.eq('rows (points)', [(row[0], row[1]) for row in rows], [('0', '0.5'), ('1', '2')])
    checks.eq('samples per point', [row[-1] for row in rows], ['6', '6'])

    # The same run as the CLI reads it: the example printed the same phi.
    cli = procs.run([args.cli_bin, 'results', 'runs/1', '--format', 'csv', '--server', address,
                     '--token-file', user_token])
    checks.eq('tapsim results exit status', cli.returncode, 0, cli.stderr)
    summary = list(csv.DictReader(io.StringIO(cli.stdout)))
    checks.eq('phi as the CLI reads it', [f'{float(p["phi"]):.5f}' for p in summary],
              [row[2] for row in rows])

    # No token, and a token of the wrong role.
    r = example(args, address, timeout=60)
    checks.eq('exit status without a token', r.returncode, 1)
    checks.true('refused as UNAUTHENTICATED', 'UNAUTHENTICATED' in r.stderr, r.stderr)
    r = example(args, address, '--token-file', worker_token, timeout=60)
    checks.eq('exit status with a worker token', r.returncode, 1)
    checks.true('refused as PERMISSION_DENIED', 'PERMISSION_DENIED' in r.stderr, r.stderr)

    checks.eq('worker exit status after SIGTERM', ps.stop(worker), 0)
    checks.eq('server exit status after SIGTERM', ps.stop(server), 0)
    return checks.passed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    procs.add_binary_args(parser)
    return procs.main_of(NAME, test, parser)


if __name__ == '__main__':
    sys.exit(main())
