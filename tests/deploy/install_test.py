#!/usr/bin/env python3
"""`cmake --install` to a temporary prefix, then the installed systemd units
through `systemd-analyze verify` (no warning allowed: an unknown key, a
missing ExecStart binary) and `systemd-analyze security --offline=yes`
(the exposure must stay "OK", at most 2.0), and the hardening the issue asks
for present in each unit. Fails where systemd-analyze is missing
(scripts/install-deps installs systemd).

    tests/deploy/install_test.py --build-dir build
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

WANT = ['DynamicUser=yes', 'NoNewPrivileges=yes', 'ProtectSystem=strict', 'ProtectHome=yes',
        'PrivateTmp=yes', 'PrivateDevices=yes', 'RestrictAddressFamilies=', 'SystemCallFilter=',
        'LimitNOFILE=', 'EnvironmentFile=']


def fail(msg):
    print(f'install_test: FAILED: {msg}\n0 passed, 1 failed', flush=True)
    return 1


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--build-dir', required=True)
    args = parser.parse_args()
    analyze = shutil.which('systemd-analyze')
    if analyze is None:
        return fail('no systemd-analyze (apt-get install systemd; scripts/install-deps)')
    with tempfile.TemporaryDirectory(prefix='tapsim-install-') as prefix:
        r = subprocess.run(['cmake', '--install', args.build_dir, '--prefix', prefix],
                           capture_output=True, text=True, timeout=300)
        if r.returncode != 0:
            return fail(f'cmake --install: {r.stdout}{r.stderr}')
        passed = 0
        for f in ['bin/tapsim', 'bin/tapsim-server', 'bin/tapsim-worker', 'bin/tapsim-autoscale',
                  'share/tapsim/slurm/tapsim-worker.sbatch',
                  'share/tapsim/systemd/server.env.example',
                  'share/tapsim/systemd/worker.env.example']:
            if not os.access(os.path.join(prefix, f), os.R_OK):
                return fail(f'{f} was not installed')
            passed += 1
        units = [os.path.join(prefix, 'lib/systemd/system', u)
                 for u in ('tapsim-server.service', 'tapsim-worker.service')]
        for unit in units:
            text = open(unit).read()
            name = os.path.basename(unit)
            exec_start = re.search(r'^ExecStart=(\S+)', text, re.M).group(1)
            if exec_start != os.path.join(prefix, 'bin', name.replace('.service', '')):
                return fail(f'{name}: ExecStart={exec_start} is not the installed binary')
            missing = [w for w in WANT if not re.search('^' + re.escape(w), text, re.M)]
            if missing or not re.search(r'^CapabilityBoundingSet=$', text, re.M):
                return fail(f'{name}: missing {missing or ["an empty CapabilityBoundingSet="]}')
            stop = int(re.search(r'^TimeoutStopSec=(\d+)', text, re.M).group(1))
            if stop <= 35:  # the server's 30 s drain and 5 s grace; a worker's last tap
                return fail(f'{name}: TimeoutStopSec={stop} leaves no room for the drain')
            if '0.0.0.0' in re.sub(r'^#.*$', '', text, flags=re.M):
                return fail(f'{name}: listens beyond loopback by default')
            passed += 1
        r = subprocess.run([analyze, 'verify', *units], capture_output=True, text=True,
                           timeout=120)
        if r.returncode != 0 or r.stdout.strip() or r.stderr.strip():
            return fail(f'systemd-analyze verify: exit {r.returncode}\n{r.stdout}{r.stderr}')
        passed += 1
        for unit in units:
            r = subprocess.run([analyze, 'security', '--offline=yes', unit], capture_output=True,
                               text=True, timeout=120)
            m = re.search(r'Overall exposure level for \S+: ([\d.]+) (\w+)', r.stdout + r.stderr)
            if m is None or float(m.group(1)) > 2.0:
                return fail(f'systemd-analyze security {os.path.basename(unit)}: '
                            f'{m.group(0) if m else r.stdout[-500:] + r.stderr[-500:]}')
            print(f'install_test: {m.group(0)}')
            passed += 1
    print(f'install_test: PASSED\n{passed} passed, 0 failed', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
