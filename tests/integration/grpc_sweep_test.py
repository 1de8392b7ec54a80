#!/usr/bin/env python3
"""examples/grpc_sweep.py against a real server, with stubs made by Debian's
python3-grpc-tools (issue 21, item 2).

Makes the Python stubs here with `python3 -m grpc_tools.protoc` (the protoc
that python3-grpc-tools bundles, older than proto3 `optional`) into a
temporary folder, starts tapsim-server on 127.0.0.1 (an OS-chosen port, a
temporary database, one embedded worker, --no-auth on loopback), runs the
example and checks what it prints and writes: the run succeeded, one row per
point with phi as the CLI reads it, the point filter, the blocks of the
error, packings whose species is the dummy X; and a sweep of too few taps
shows "n/a", never "+- 0". Everything is stopped by PID.

    tests/integration/grpc_sweep_test.py --server-bin build/server/tapsim-server \\
        --worker-bin build/worker/tapsim-worker --cli-bin build/client/tapsim \\
        --example examples/grpc_sweep.py --stubs unused --proto-dir proto

Exit 0 pass, 1 fail, 77 skipped (no python3-grpcio or python3-grpc-tools).
"""
import argparse
import csv
import glob
import io
import os
import sys

import procs
from procs import Checks

NAME = 'grpc_sweep_test'

# The README's one-liners (grpcurl is not in Debian 12): health, then the
# services by reflection v1 with the stubs made here.
HEALTH = ("import grpc,sys; r=grpc.insecure_channel(sys.argv[1]).unary_unary("
          "'/grpc.health.v1.Health/Check')(b'',timeout=5); print('SERVING' if r==b'\\x08\\x01' else r)")
LIST = ("import grpc,sys; sys.path.insert(0,sys.argv[2]); from tapsim.v1 import reflection_v1_pb2 as r,"
        " reflection_v1_pb2_grpc as g; print(*(s.name for x in g.ServerReflectionStub("
        "grpc.insecure_channel(sys.argv[1])).ServerReflectionInfo(iter([r.ServerReflectionRequest("
        "list_services='')])) for s in x.list_services_response.service), sep='\\n')")


def make_stubs(proto_dir, out):
    protos = sorted(glob.glob(os.path.join(proto_dir, 'tapsim', 'v1', '*.proto')))
    return procs.run([sys.executable, '-m', 'grpc_tools.protoc', '-I', proto_dir,
                      f'--python_out={out}', f'--grpc_python_out={out}', *protos])


def example(args, stubs, address, *extra):
    return procs.run([sys.executable, args.example, '--stubs', stubs, '--server', address,
                      '--particles', '30', '--equilibrate', '2', *extra], timeout=240,
                     env={k: v for k, v in os.environ.items() if k != 'TAPSIM_TOKEN'})


def test(args, tmp, ps):
    try:
        import grpc  # noqa: F401
        import grpc_tools  # noqa: F401
    except ImportError as e:
        print(f'SKIPPED: {sys.executable}: {e} (apt-get install python3-grpcio '
              'python3-grpc-tools)', flush=True)
        return None
    checks = Checks(NAME)
    stubs = os.path.join(tmp, 'stubs')
    os.makedirs(stubs)
    r = make_stubs(args.proto_dir, stubs)
    checks.eq('python3 -m grpc_tools.protoc compiles the protos', r.returncode, 0, r.stderr)

    db = os.path.join(tmp, 'lab.db')
    port_file = os.path.join(tmp, 'port')
    server = ps.start('server', [args.server_bin, '--db', db, '--listen', '127.0.0.1:0',
                                 '--port-file', port_file, '--embedded-workers', '1',
                                 '--no-auth', '--reflection'])
    address = f'127.0.0.1:{procs.wait_port_file(port_file, server, "tapsim-server")}'

    beds = os.path.join(tmp, 'beds')
    r = example(args, stubs, address, '--eps', '0.5,2', '--average', '16', '--packings', beds)
    checks.eq('example exit status', r.returncode, 0, r.stdout + r.stderr)
    checks.true('the run succeeded', 'runs/1: SUCCEEDED' in r.stderr, r.stderr[-1000:])
    lines = r.stdout.strip().splitlines()
    checks.eq('header', lines[0].split(), ['point', 'epsilon', 'phi', 'blocks', 'converged',
                                           'samples'])
    rows = [line.split() for line in lines[1:]]
    checks.eq('one row per point', [(row[0], row[1]) for row in rows], [('0', '0.5'), ('1', '2')])
    checks.eq('samples per point', [row[-1] for row in rows], ['16', '16'])
    checks.true('blocks of the error reported', all(int(row[5]) >= 8 for row in rows), r.stdout)
    cli = procs.run([args.cli_bin, 'results', 'runs/1', '--format', 'csv', '--server', address])
    checks.eq('tapsim results exit status', cli.returncode, 0, cli.stderr)
    summary = list(csv.DictReader(io.StringIO(cli.stdout)))
    checks.eq('phi as the CLI reads it', [f'{float(p["phi"]):.5f}' for p in summary],
              [row[2] for row in rows])
    checks.eq('blocks as the CLI reads them', [p['phi_blocks'] for p in summary],
              [row[5] for row in rows])
    for k in (0, 1):
        with open(os.path.join(beds, f'point-{k}.xyz')) as f:
            xyz = f.read().splitlines()
        checks.eq(f'point-{k}.xyz: a line per particle', int(xyz[0]), 30)
        checks.true(f'point-{k}.xyz: species X (a dummy element for ASE)',
                    all(line.split()[0] == 'X' for line in xyz[2:]), xyz[2])

    # Four measured taps: no error bar, and never "+- 0".
    r = example(args, stubs, address, '--eps', '1', '--average', '4', '--seed', '2')
    checks.eq('short example exit status', r.returncode, 0, r.stdout + r.stderr)
    checks.true('an error n/a', '+- n/a' in r.stdout, r.stdout)
    checks.true('no zero error', '+- 0.00000' not in r.stdout, r.stdout)

    # Health and reflection v1 without grpcurl: the README's one-liners.
    r = procs.run([sys.executable, '-c', HEALTH, address])
    checks.eq('health one-liner', (r.returncode, r.stdout.strip()), (0, 'SERVING'), r.stderr)
    r = procs.run([sys.executable, '-c', LIST, address, stubs])
    checks.eq('reflection v1 list exit status', r.returncode, 0, r.stderr)
    names = r.stdout.split()
    for service in ('tapsim.v1.TapSim', 'grpc.health.v1.Health',
                    'grpc.reflection.v1.ServerReflection',
                    'grpc.reflection.v1alpha.ServerReflection'):
        checks.true(f'reflection v1 lists {service}', service in names, r.stdout)
    sys.path.insert(0, stubs)
    import grpc
    from google.protobuf import descriptor_pb2
    from tapsim.v1 import reflection_v1_pb2 as rpb, reflection_v1_pb2_grpc as rgrpc
    stub = rgrpc.ServerReflectionStub(grpc.insecure_channel(address))
    answers = list(stub.ServerReflectionInfo(iter([
        rpb.ServerReflectionRequest(file_containing_symbol='tapsim.v1.TapSim'),
        rpb.ServerReflectionRequest(file_containing_symbol='tapsim.v1.NoSuch')]), timeout=10))
    files = []
    for blob in answers[0].file_descriptor_response.file_descriptor_proto:
        fd = descriptor_pb2.FileDescriptorProto()
        fd.ParseFromString(blob)
        files.append(fd.name)
    checks.true('v1 describes TapSim with its imports',
                files[:1] == ['tapsim/v1/tapsim.proto'] and 'tapsim/v1/sweep.proto' in files,
                str(files))
    checks.eq('v1 says NOT_FOUND for an unknown symbol', answers[1].error_response.error_code, 5)

    checks.eq('server exit status after SIGTERM', ps.stop(server), 0)
    return checks.passed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    procs.add_binary_args(parser)
    parser.add_argument('--proto-dir', required=True, help='the proto/ folder of the source')
    return procs.main_of(NAME, test, parser)


if __name__ == '__main__':
    sys.exit(main())
