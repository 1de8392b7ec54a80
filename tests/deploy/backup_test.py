#!/usr/bin/env python3
"""Backups of a live server (issue 17, "Backups").

A tapsim-server (one embedded worker, loopback, --no-auth) with
--backup-dir/--backup-every 1s/--backup-keep 2 finishes run A and is in the
middle of run B when `tapsim-server backup --db ... --to ...` copies its
database. Then:

- the copy passes PRAGMA integrity_check (Python's sqlite3), and is one
  file (no -wal beside it);
- it holds run A byte for byte: A's samples and points CSV from a server on
  the copy equal those from the live server;
- a server started on the copy (the restore) finishes run B, whose CSVs
  then equal those of the live server's own B;
- the scheduled backups: at least one was written, never more than 2 kept,
  each passing integrity_check.

    tests/deploy/backup_test.py --server-bin build/server/tapsim-server \\
        --cli-bin build/client/tapsim

Exit 0 pass, 1 fail.
"""
import argparse
import glob
import os
import sqlite3
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'integration'))
import procs  # noqa: E402
from procs import Checks, Failure, log  # noqa: E402

NAME = 'backup_test'
SPEC = ['--model', 'C', '--particles', '30', '--width', '6', '--equilibrate', '10', '--seed', '3']
RUN_A = SPEC + ['--eps', '1', '--average', '40']
RUN_B = SPEC + ['--eps', '1,2,3', '--average', '300']


def cli(args, address, *argv, timeout=120):
    r = procs.run([args.cli_bin, *argv, '--server', address], timeout=timeout)
    if r.returncode != 0:
        raise Failure(f'tapsim {" ".join(argv)}: exit {r.returncode}: {r.stderr}')
    return r.stdout


def start_server(args, ps, name, db, *extra):
    port_file = os.path.join(ps.tmp, f'{name}.port')
    p = ps.start(name, [args.server_bin, '--db', db, '--listen', '127.0.0.1:0', '--no-auth',
                        '--embedded-workers', '1', '--port-file', port_file, *extra])
    return p, f'127.0.0.1:{procs.wait_port_file(port_file, p, name)}'


def state(args, address, run):
    out = cli(args, address, 'status', run, '--format', 'csv').splitlines()
    header, row = out[0].split(','), out[1].split(',')
    return row[header.index('state')]


def wait_state(args, address, run, want, timeout):
    deadline = time.time() + timeout
    got = None
    while time.time() < deadline:
        got = state(args, address, run)
        if got == want:
            return
        time.sleep(0.3)
    raise Failure(f'{run} is {got}, not {want}, after {timeout} s')


def csvs(args, address, run):
    return (cli(args, address, 'results', run, '--samples', '--format', 'csv'),
            cli(args, address, 'results', run, '--format', 'csv'))


def integrity(path):
    with sqlite3.connect(f'file:{path}?mode=ro', uri=True) as db:
        return db.execute('PRAGMA integrity_check').fetchone()[0]


def test(args, tmp, ps):
    checks = Checks(NAME)
    db = os.path.join(tmp, 'lab.db')
    backups = os.path.join(tmp, 'backups')
    os.mkdir(backups)
    live, address = start_server(args, ps, 'live', db, '--backup-dir', backups,
                                 '--backup-every', '1s', '--backup-keep', '2')
    run_a = cli(args, address, 'submit', *RUN_A).strip().splitlines()[-1]
    wait_state(args, address, run_a, 'SUCCEEDED', 120)
    run_b = cli(args, address, 'submit', *RUN_B).strip().splitlines()[-1]
    wait_state(args, address, run_b, 'RUNNING', 60)
    time.sleep(1.5)  # B well under way: samples being written as the copy is taken

    copy = os.path.join(tmp, 'copy.db')
    r = procs.run([args.server_bin, 'backup', '--db', db, '--to', copy])
    checks.eq('tapsim-server backup while the server writes: exit status', r.returncode, 0,
              r.stderr)
    checks.eq('... run B was still running when it was taken', state(args, address, run_b),
              'RUNNING')
    r2 = procs.run([args.server_bin, 'backup', '--db', db, '--to', copy])
    checks.eq('a second backup onto the same file is refused (exit 2)', r2.returncode, 2,
              r2.stderr)
    checks.eq('the copy passes PRAGMA integrity_check', integrity(copy), 'ok')
    checks.true('the copy is one file (no -wal beside it)', not os.path.exists(copy + '-wal'))

    wait_state(args, address, run_b, 'SUCCEEDED', 240)
    live_a, live_b = csvs(args, address, run_a), csvs(args, address, run_b)
    scheduled = sorted(glob.glob(os.path.join(backups, '*.db')))
    checks.true('scheduled backups were written, at most --backup-keep 2 kept',
                1 <= len(scheduled) <= 2, str(scheduled) + '\n' + ps.tail('live'))
    checks.true('... each passes integrity_check',
                all(integrity(p) == 'ok' for p in scheduled), str(scheduled))
    checks.eq('the live server stops with exit 0', ps.stop(live), 0)

    # The restore: a server on the copy.
    restored, address2 = start_server(args, ps, 'restored', copy)
    checks.true('the restored server holds run A byte for byte',
                csvs(args, address2, run_a) == live_a)
    wait_state(args, address2, run_b, 'SUCCEEDED', 240)
    checks.true('it finished run B, the same bytes as the live server did',
                csvs(args, address2, run_b) == live_b)
    checks.eq('the restored server stops with exit 0', ps.stop(restored), 0)
    return checks.passed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--server-bin', required=True)
    parser.add_argument('--cli-bin', required=True)
    args = parser.parse_args()
    return procs.run_checks(NAME, test, args, (args.server_bin, args.cli_bin),
                            extra_errors=(sqlite3.Error,))


if __name__ == '__main__':
    sys.exit(main())
