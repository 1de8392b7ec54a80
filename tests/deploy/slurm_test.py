#!/usr/bin/env python3
"""tapsim workers on a real Slurm (issue 17, "A real Slurm test in CI").

In a temporary directory: a one-node Slurm cluster (munged, slurmctld and
slurmd started here, no systemd, stopped by PID: slurm_cluster.py), a
tapsim-server on 127.0.0.1 with tokens required, and the project's job
script deploy/slurm/tapsim-worker.sbatch submitted unchanged. Then:

1. the script without TAPSIM_SERVER: the job fails at once, saying why;
2. a sweep is submitted; a job of the script with two tasks on the node
   (--ntasks-per-node=2, one CPU each: a worker of one slot per task)
   leases its tasks, and `tapsim status` shows each lease held by its own
   slurm-<job>-<node>-<rank>/<slot>;
3. mid-sweep, `scancel --signal=TERM`: the workers checkpoint, hand the
   tasks back and exit 0 (the job COMPLETED), tasks QUEUED again;
4. tapsim-autoscale (a viewer token) sees the waiting tasks, submits a new
   job of the script, whose workers resume the tasks from their checkpoints
   and finish the sweep, then exit by themselves once idle (the job
   COMPLETED without a scancel);
5. the results: exactly the expected number of samples, each (point, tap)
   once, and the samples and points CSV byte-identical to an uninterrupted
   `tapsim run` of the same spec.

    tests/deploy/slurm_test.py --server-bin build/server/tapsim-server \\
        --worker-bin build/worker/tapsim-worker --cli-bin build/client/tapsim \\
        --autoscale-bin build/autoscale/tapsim-autoscale \\
        --job-script deploy/slurm/tapsim-worker.sbatch

It needs root and Debian's slurm-wlm and munge (scripts/install-deps). Where
they are missing it FAILS, so that CI never passes it silently; set
TAPSIM_SKIP_SLURM_TEST=1 to skip it (exit 77) on a machine without them.
Exit 0 pass, 1 fail, 77 skipped.
"""
import argparse
import csv
import io
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'integration'))
import procs  # noqa: E402
from procs import Checks, Failure, log  # noqa: E402
from slurm_cluster import SlurmCluster, missing_binaries  # noqa: E402

NAME = 'slurm_test'
# Two points of 10 + 500 taps of a small model-C bed: about 20 s of CPU here
# (30-60 taps/s a task), so the preemption, 40 taps in, lands mid-task even
# on a core several times faster.
SPEC = ['--model', 'C', '--particles', '30', '--width', '6', '--eps', '1,2',
        '--equilibrate', '10', '--average', '500', '--seed', '7']
SAMPLES = 2 * 500
NODE = 'tapsimnode'


def cli(args, *argv, timeout=60):
    r = procs.run([args.cli_bin, *argv], timeout=timeout)
    if r.returncode != 0:
        raise Failure(f'tapsim {" ".join(argv)}: exit {r.returncode}: {r.stderr}')
    return r.stdout


def status(args, user, run):
    return json.loads(cli(args, 'status', run, *user, '--format', 'json'))


def wait_for(what, cond, timeout, detail=lambda: ''):
    deadline = time.time() + timeout
    while time.time() < deadline:
        got = cond()
        if got:
            return got
        time.sleep(0.5)
    raise Failure(f'timed out ({timeout} s) waiting for {what}\n{detail()}')


def read(path):
    try:
        with open(path, errors='replace') as f:
            return f.read()
    except FileNotFoundError:
        return ''


def job_log(tmp, job):
    # %A_%a: a job that is not an array element has index 4294967294 (NO_VAL).
    return read(os.path.join(tmp, f'tapsim-worker-{job}_4294967294.log'))


def test(args, tmp, ps):
    checks = Checks(NAME)
    db = os.path.join(tmp, 'lab.db')
    user_file, worker_file, viewer_file = (os.path.join(tmp, f) for f in
                                           ('ada.token', 'nodes.token', 'scaler.token'))
    procs.make_token(args.server_bin, db, 'ada', 'submitter', user_file)
    procs.make_token(args.server_bin, db, 'cluster', 'worker', worker_file)
    procs.make_token(args.server_bin, db, 'autoscale', 'viewer', viewer_file)
    port_file = os.path.join(tmp, 'port')
    server = ps.start('server', [args.server_bin, '--db', db, '--listen', '127.0.0.1:0',
                                 '--port-file', port_file, '--lease-ttl', '10'])
    address = f'127.0.0.1:{procs.wait_port_file(port_file, server, "tapsim-server")}'
    user = ['--server', address, '--token-file', user_file]

    with SlurmCluster(os.path.join(tmp, 'slurm'), cpus=2, node=NODE) as cluster:
        log(NAME, 'slurm is up: one node, 2 CPUs')
        base_env = dict(os.environ, TAPSIM_WORKER=args.worker_bin,
                        TAPSIM_TOKEN_FILE=worker_file, TAPSIM_EXIT_WHEN_IDLE='5s',
                        TAPSIM_GIVE_UP_AFTER='2m')
        base_env.pop('TAPSIM_SERVER', None)
        base_env.pop('TAPSIM_TOKEN', None)
        job_env = dict(base_env, TAPSIM_SERVER=address)

        # 1. No TAPSIM_SERVER: the job fails at once and says why.
        job = cluster.sbatch([args.job_script], env=base_env, cwd=tmp)
        state = cluster.wait_state(job, {'FAILED', 'COMPLETED'}, timeout=60)
        checks.eq('the job without TAPSIM_SERVER: its state', state, 'FAILED')
        checks.true('... its log says TAPSIM_SERVER is not set (the %A_%a log name)',
                    'TAPSIM_SERVER is not set' in job_log(tmp, job), job_log(tmp, job))

        # 2. A sweep, and a job of the script (two slots) leasing its tasks.
        run = cli(args, 'submit', *SPEC, *user).strip().splitlines()[-1]
        checks.true('a run name', run.startswith('runs/'), run)
        first = cluster.sbatch(['--ntasks-per-node=2', '--cpus-per-task=1', args.job_script],
                               env=job_env, cwd=tmp)
        prefix = f'slurm-{first}-{NODE}-'

        def leased_by_first():
            s = status(args, user, run)
            tasks = s.get('tasks', [])
            held = [t for t in tasks if t.get('worker', '').startswith(prefix)]
            done = sum(int(t.get('tapsDone', 0)) for t in tasks)
            return s if len(held) == 2 and done >= 40 else None

        s = wait_for('both tasks leased by the first job, 40 taps done', leased_by_first, 120,
                     lambda: job_log(tmp, first) + cluster.logs())
        workers = sorted(t['worker'] for t in s['tasks'])
        checks.eq('tapsim status names the Slurm job, node and rank of each lease', workers,
                  [prefix + '0/0', prefix + '1/0'])
        checks.eq('each task ran its own worker, one slot from --cpus-per-task=1',
                  job_log(tmp, first).count(', 1 slot, server '), 2, job_log(tmp, first))

        # 3. Preempted mid-sweep.
        taps_before = int(s['tapsDone'])
        cluster.scancel(['--signal=TERM', first])
        state = cluster.wait_state(first, {'COMPLETED', 'FAILED', 'CANCELLED', 'TIMEOUT'}, 90)
        first_log = job_log(tmp, first)
        checks.eq('the preempted job ended with exit 0 (COMPLETED)', state, 'COMPLETED',
                  first_log)
        checks.eq('... each worker released its task', first_log.count('released ('), 2,
                  first_log)
        s = status(args, user, run)
        checks.true('... the run is unfinished, its tasks QUEUED again',
                    s['state'] == 'RUNNING' and
                    all(t['state'] == 'QUEUED' for t in s['tasks']), json.dumps(s)[:2000])
        checks.true('... with the progress they had', int(s['tapsDone']) >= taps_before,
                    f'{s["tapsDone"]} < {taps_before}')

        # 4. The autoscaler resumes it, without a person.
        # sbatch passes the autoscaler's environment on to the jobs it submits:
        # TAPSIM_SERVER, the worker token's file.
        with open(os.path.join(tmp, 'autoscale.log'), 'wb') as out:
            scaler = subprocess.Popen(
                [args.autoscale_bin, '--server', address, '--token-file', viewer_file,
                 '--job-script', args.job_script, '--slurm-max-jobs', '1',
                 '--slots-per-job', '2', '--sbatch-arg=--cpus-per-task=2',
                 f'--sbatch-arg=--chdir={tmp}', '--poll', '1s'],
                stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                env=dict(job_env, SLURM_CONF=cluster.conf))
        ps.procs.append(('autoscale', scaler))

        def finished():
            s = status(args, user, run)
            return s if s['state'] in ('SUCCEEDED', 'FAILED', 'CANCELLED') else None

        s = wait_for('the run to finish', finished, 180,
                     lambda: ps.tails() + cluster.logs())
        checks.eq('the resumed run', s['state'], 'SUCCEEDED', json.dumps(s)[:2000])
        scaler_log = read(os.path.join(tmp, 'autoscale.log'))
        submitted = [line.split('submitted Slurm job ')[1].split()[0]
                     for line in scaler_log.splitlines() if 'submitted Slurm job ' in line]
        checks.eq('the autoscaler submitted one job', len(submitted), 1, scaler_log)
        second = submitted[0]
        state = cluster.wait_state(second, {'COMPLETED', 'FAILED', 'CANCELLED', 'TIMEOUT'}, 60)
        second_log = job_log(tmp, second)
        checks.eq("the autoscaler's job ended by itself once idle (COMPLETED)", state,
                  'COMPLETED', second_log)
        checks.true('... its one worker took two slots from --cpus-per-task=2',
                    f'slurm-{second}-{NODE}-0, 2 slots, server ' in second_log, second_log)
        checks.eq('... its workers resumed both tasks from their checkpoints',
                  second_log.count(': resumed at tap '), 2, second_log)
        checks.true('... and exited for --exit-when-idle', '--exit-when-idle' in second_log,
                    second_log)
        attempts = [int(t['attempt']) for t in s['tasks']]
        checks.eq('each task took two attempts (preempted once)', attempts, [2, 2])
        checks.eq('no failure was counted', [t['failures'] for t in s['tasks']], [0, 0])
        checks.eq('the autoscaler exit status on SIGTERM', ps.stop(scaler), 0)

    # 5. Exact counts, and the same bytes as an uninterrupted run.
    samples = cli(args, 'results', run, '--samples', '--format', 'csv', *user)
    points = cli(args, 'results', run, '--format', 'csv', *user)
    rows = list(csv.DictReader(io.StringIO(samples)))
    checks.eq('samples stored', len(rows), SAMPLES)
    checks.eq('each (point, tap) once', len({(r['point'], r['tap']) for r in rows}), SAMPLES)
    ref_db = os.path.join(tmp, 'ref.db')
    ref_samples = os.path.join(tmp, 'ref-samples.csv')
    r = procs.run([args.cli_bin, 'run', *SPEC, '--db', ref_db, '--samples', '--format', 'csv',
                   '--out', ref_samples, '-q'], timeout=300)
    if r.returncode != 0:
        raise Failure(f'tapsim run: exit {r.returncode}: {r.stderr}')
    r = procs.run([args.cli_bin, 'run', *SPEC, '--db', ref_db, '--format', 'csv', '-q'])
    checks.true('the samples CSV is byte-identical to an uninterrupted tapsim run',
                samples == read(ref_samples))
    checks.true('the points CSV is byte-identical to it', points == r.stdout,
                f'{points}\n---\n{r.stdout}')
    return checks.passed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--server-bin', required=True)
    parser.add_argument('--worker-bin', required=True)
    parser.add_argument('--cli-bin', required=True)
    parser.add_argument('--autoscale-bin', required=True)
    parser.add_argument('--job-script', required=True)
    args = parser.parse_args()
    why = ''
    if os.geteuid() != 0:
        why = 'not root (slurmd must run job steps as their user)'
    elif missing_binaries():
        why = f'missing {", ".join(missing_binaries())} (scripts/install-deps installs them)'
    if why:
        if os.environ.get('TAPSIM_SKIP_SLURM_TEST') == '1':
            log(NAME, f'SKIPPED (TAPSIM_SKIP_SLURM_TEST=1): {why}')
            return procs.SKIP
        log(NAME, f'FAILED: cannot run Slurm here: {why}; set TAPSIM_SKIP_SLURM_TEST=1 to skip')
        return 1
    for a in ('server_bin', 'worker_bin', 'cli_bin', 'autoscale_bin', 'job_script'):
        setattr(args, a, os.path.abspath(getattr(args, a)))  # jobs run in another folder
    return procs.run_checks(NAME, test, args,
                            (args.server_bin, args.worker_bin, args.cli_bin, args.autoscale_bin),
                            extra_errors=(RuntimeError,), tmp_mode=0o755)


if __name__ == '__main__':
    sys.exit(main())
