#!/usr/bin/env python3
"""TLS end to end (issue 15, "Tests"), with certificates made in the test.

In a temporary directory, Debian's openssl makes a CA, a server certificate
for 127.0.0.1 (subjectAltName IP:127.0.0.1) and a client certificate. Then:

1. tapsim-server with --tls-cert/--tls-key, tokens required, gRPC and HTTPS
   on 127.0.0.1 (OS-chosen ports); a tapsim-worker with --tls-ca and a worker
   token runs what the CLI (--tls-ca, a submitter's token) submits and
   watches; `curl --cacert` reads the run and its CSV over HTTPS, and signs
   in with a Secure cookie. Refused: plaintext gRPC and plain http:// to the
   TLS ports, curl without the CA, the CLI trusting another CA.
2. The same database served with --tls-client-ca too: the CLI, which has no
   client certificate, is refused; examples/grpc_client.py with the client
   certificate submits and watches a run (embedded workers run it). (That
   half is skipped where python3-grpcio or the stubs are missing.)

Every process is stopped by PID.

    tests/integration/tls_test.py --server-bin build/server/tapsim-server \\
        --worker-bin build/worker/tapsim-worker --cli-bin build/client/tapsim \\
        --example examples/grpc_client.py --stubs build/examples/python

Exit 0 pass, 1 fail, 77 skipped (no openssl or curl).
"""
import argparse
import json
import os
import shutil
import sys

import procs
from procs import Checks, Failure, log

NAME = 'tls_test'

LEAF_CNF = """[req]
distinguished_name = dn
prompt = no
[dn]
CN = {cn}
"""
CA_CNF = LEAF_CNF + """[v3_ca]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign
subjectKeyIdentifier = hash
"""
SERVER_EXT = """basicConstraints = CA:FALSE
keyUsage = critical, digitalSignature, keyEncipherment
extendedKeyUsage = serverAuth
subjectAltName = IP:127.0.0.1
"""
CLIENT_EXT = """basicConstraints = CA:FALSE
keyUsage = critical, digitalSignature, keyEncipherment
extendedKeyUsage = clientAuth
"""
EC_KEY = ['-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:prime256v1', '-nodes']


def openssl(*argv):
    r = procs.run(['openssl', *argv], timeout=60)
    if r.returncode != 0:
        raise Failure(f'openssl {" ".join(argv)}: exit {r.returncode}: {r.stderr}')


def write(path, text):
    with open(path, 'w') as f:
        f.write(text)
    return path


def make_ca(d, name):
    cnf = write(os.path.join(d, f'{name}.cnf'), CA_CNF.format(cn=f'tapsim test {name}'))
    key, pem = os.path.join(d, f'{name}.key'), os.path.join(d, f'{name}.pem')
    openssl('req', '-x509', '-new', *EC_KEY, '-keyout', key, '-out', pem, '-days', '2',
            '-config', cnf, '-extensions', 'v3_ca')
    return pem, key


def make_leaf(d, name, cn, ext, ca_pem, ca_key):
    cnf = write(os.path.join(d, f'{name}.cnf'), LEAF_CNF.format(cn=cn))
    extfile = write(os.path.join(d, f'{name}.ext'), ext)
    key, csr, pem = (os.path.join(d, f'{name}.{e}') for e in ('key', 'csr', 'pem'))
    openssl('req', '-new', *EC_KEY, '-keyout', key, '-out', csr, '-config', cnf)
    openssl('x509', '-req', '-in', csr, '-CA', ca_pem, '-CAkey', ca_key, '-CAcreateserial',
            '-out', pem, '-days', '2', '-extfile', extfile)
    return pem, key


def curl(*argv):
    return procs.run(['curl', '-sS', '--max-time', '20', *argv], timeout=60)


def start_server(args, ps, tmp, name, db, cert, key, *extra):
    port_file, http_file = os.path.join(tmp, f'{name}.port'), os.path.join(tmp, f'{name}.http')
    server = ps.start(name, [args.server_bin, '--db', db, '--listen', '127.0.0.1:0',
                             '--port-file', port_file, '--http', '127.0.0.1:0',
                             '--http-port-file', http_file, '--tls-cert', cert, '--tls-key', key,
                             *extra])
    grpc_port = procs.wait_port_file(port_file, server, name)
    http_port = procs.wait_port_file(http_file, server, name)
    log(NAME, f'{name}: gRPC 127.0.0.1:{grpc_port}, HTTPS 127.0.0.1:{http_port}')
    return server, f'127.0.0.1:{grpc_port}', http_port


def test(args, tmp, ps):
    for tool in ('openssl', 'curl'):
        if not shutil.which(tool):
            print(f'SKIPPED: {tool} is not installed', flush=True)
            return None
    checks = Checks(NAME)
    ca, ca_key = make_ca(tmp, 'ca')
    other_ca, _ = make_ca(tmp, 'other-ca')
    cert, key = make_leaf(tmp, 'server', '127.0.0.1', SERVER_EXT, ca, ca_key)
    client_cert, client_key = make_leaf(tmp, 'client', 'worker1', CLIENT_EXT, ca, ca_key)
    log(NAME, 'certificates made')

    db = os.path.join(tmp, 'lab.db')
    user_file, worker_file = os.path.join(tmp, 'ada.token'), os.path.join(tmp, 'node1.token')
    token = procs.make_token(args.server_bin, db, 'ada', 'submitter', user_file)
    procs.make_token(args.server_bin, db, 'node1', 'worker', worker_file)

    # ---- 1. TLS for gRPC and HTTPS ----
    server, address, http_port = start_server(args, ps, tmp, 'server', db, cert, key)
    https = f'https://127.0.0.1:{http_port}'
    worker = ps.start('worker', [args.worker_bin, '--server', address, '--slots', '1', '--id', 'w1',
                                 '--tls-ca', ca, '--token-file', worker_file])
    tls = ['--server', address, '--tls-ca', ca, '--token-file', user_file]
    r = procs.run([args.cli_bin, 'submit', '--model', 'C', '--particles', '40', '--width', '6',
                   '--eps', '0.5,2', '--equilibrate', '2', '--average', '6', '--every', '2',
                   '--seed', '3', *tls])
    checks.eq('tapsim submit over TLS: exit status', r.returncode, 0, r.stdout + r.stderr)
    run = r.stdout.strip().splitlines()[-1]
    checks.true('a run name', run.startswith('runs/'), r.stdout)
    r = procs.run([args.cli_bin, 'watch', run, *tls], timeout=180)
    checks.eq('tapsim watch over TLS (the worker ran it over TLS): exit status', r.returncode, 0,
              r.stdout[-1000:] + r.stderr)
    r = procs.run([args.cli_bin, 'results', run, '--format', 'csv', *tls])
    checks.eq('tapsim results over TLS: exit status', r.returncode, 0, r.stderr)
    checks.eq('summary rows', len([x for x in r.stdout.splitlines() if x and x[0].isdigit()]), 2)

    auth = ['-H', f'Authorization: Bearer {token}']
    r = curl('--cacert', ca, *auth, f'{https}/v1/{run}')
    checks.eq('curl --cacert: exit status', r.returncode, 0, r.stdout + r.stderr)
    got = json.loads(r.stdout)
    checks.eq('the run over HTTPS: state', got.get('state'), 'SUCCEEDED')
    checks.eq('the run over HTTPS: owner', got.get('owner'), 'ada')
    r = curl('--cacert', ca, *auth, f'{https}/v1/{run}/points?format=csv')
    checks.true('the points CSV over HTTPS', r.returncode == 0 and r.stdout.startswith('point,'),
                r.stdout[:200] + r.stderr)
    r = curl('--cacert', ca, '-i', '-X', 'POST', '-H', 'Content-Type: application/json',
             '-d', json.dumps({'token': token}), f'{https}/v1/session')
    cookie = [x for x in r.stdout.splitlines() if x.lower().startswith('set-cookie:')]
    checks.true('the dashboard cookie over HTTPS is Secure and HttpOnly',
                len(cookie) == 1 and '; Secure' in cookie[0] and '; HttpOnly' in cookie[0],
                r.stdout[:500])

    # What must not work.
    r = procs.run([args.cli_bin, 'status', run, '--server', address, '--token-file', user_file,
                   '--timeout', '5'])
    checks.true('plaintext gRPC to the TLS port fails', r.returncode != 0, r.stdout + r.stderr)
    r = procs.run([args.cli_bin, 'status', run, '--server', address, '--tls-ca', other_ca,
                   '--token-file', user_file, '--timeout', '5'])
    checks.true('a CA that did not sign the certificate is refused', r.returncode != 0, r.stdout)
    r = curl('-o', '/dev/null', '-w', '%{http_code}', f'http://127.0.0.1:{http_port}/healthz')
    checks.true('plain http:// to the HTTPS port fails', r.returncode != 0 or r.stdout != '200',
                f'exit {r.returncode}, HTTP {r.stdout}')
    r = curl(*auth, f'{https}/v1/{run}')
    checks.true('curl without the CA refuses the certificate', r.returncode != 0, r.stdout)

    checks.eq('worker exit status after SIGTERM', ps.stop(worker), 0)
    checks.eq('server exit status after SIGTERM', ps.stop(server), 0)

    # ---- 2. Client certificates required (--tls-client-ca) ----
    server, address, _ = start_server(args, ps, tmp, 'server-mtls', db, cert, key,
                                      '--tls-client-ca', ca, '--embedded-workers', '1')
    r = procs.run([args.cli_bin, 'status', run, '--server', address, '--tls-ca', ca,
                   '--token-file', user_file, '--timeout', '5'])
    checks.true('without a client certificate, gRPC is refused', r.returncode != 0, r.stdout)
    missing = procs.grpc_python_missing(args.stubs)
    if missing:
        log(NAME, f'skipped the client-certificate call: {missing}')
    else:
        r = procs.run([sys.executable, args.example, '--stubs', args.stubs, '--server', address,
                       '--tls-ca', ca, '--tls-cert', client_cert, '--tls-key', client_key,
                       '--token-file', user_file, '--eps', '1', '--seed', '4'], timeout=180)
        checks.eq('grpc_client.py with a client certificate: exit status', r.returncode, 0,
                  r.stdout + r.stderr)
        checks.true('its run succeeded', 'SUCCEEDED' in r.stderr, r.stderr[-1000:])
    checks.eq('server exit status after SIGTERM', ps.stop(server), 0)
    return checks.passed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    procs.add_binary_args(parser)
    return procs.main_of(NAME, test, parser)


if __name__ == '__main__':
    sys.exit(main())
