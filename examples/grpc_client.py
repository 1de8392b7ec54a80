#!/usr/bin/env python3
"""Submit a tapping sweep to a tapsim server over gRPC, watch it, print its results.

Uses Debian's python3-grpcio and stubs generated from proto/tapsim/v1/*.proto
at build time (the CMake target tapsim_python_stubs writes them into
<build>/examples/python; nothing generated is committed):

    cmake --build build --target tapsim_python_stubs
    build/server/tapsim-server token create --db lab.db --user "$USER" --role submitter \
        | tail -n 1 > token && chmod 600 token
    build/server/tapsim-server --db lab.db --listen 127.0.0.1:7070 --embedded-workers 2 &
    examples/grpc_client.py --stubs build/examples/python --server 127.0.0.1:7070 --token-file token

For a server with --tls-cert, give --tls-ca CA.pem (and, when it asks for
client certificates with --tls-client-ca, --tls-cert and --tls-key). It
submits a small model-C sweep of disks, follows WatchRun (progress on
stderr), then prints one row per intensity point: epsilon, phi and its
standard error, phi in the half-width window, arches per tap, mean arch size
and the number of samples. Exit status: 0 when the run succeeded, 1 when it
did not, 2 for bad input.
"""

import argparse
import os
import sys


def load_stubs(stubs_dir):
    """The generated modules, from --stubs (or $TAPSIM_PY_STUBS)."""
    if stubs_dir:
        sys.path.insert(0, stubs_dir)
    try:
        import grpc  # noqa: F401  (Debian: python3-grpcio)
        from tapsim.v1 import sweep_pb2, tapsim_pb2, tapsim_pb2_grpc
    except ImportError as e:
        raise SystemExit(
            "grpc_client.py: %s\n(install python3-grpcio, and build the stubs with "
            "`cmake --build build --target tapsim_python_stubs`, then give "
            "--stubs build/examples/python)" % e)
    return grpc, sweep_pb2, tapsim_pb2, tapsim_pb2_grpc


def read_file(path, what):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        print("grpc_client.py: %s %s: %s" % (what, path, e.strerror), file=sys.stderr)
        sys.exit(2)


def channel_for(grpc, args):
    if not args.tls_ca:
        return grpc.insecure_channel(args.server)
    if bool(args.tls_cert) != bool(args.tls_key):
        print("grpc_client.py: --tls-cert and --tls-key: give both, or neither", file=sys.stderr)
        sys.exit(2)
    creds = grpc.ssl_channel_credentials(
        root_certificates=read_file(args.tls_ca, "--tls-ca"),
        private_key=read_file(args.tls_key, "--tls-key") if args.tls_key else None,
        certificate_chain=read_file(args.tls_cert, "--tls-cert") if args.tls_cert else None)
    return grpc.secure_channel(args.server, creds)


def mean(estimate, digits):
    return "-" if estimate.mean != estimate.mean else "%.*f" % (digits, estimate.mean)


def fmt(estimate, digits=5):
    if estimate.mean != estimate.mean:  # NaN: the model detects no arches
        return "-"
    if estimate.err > 0:
        return "%.*f +- %.*f" % (digits, estimate.mean, digits, estimate.err)
    return "%.*f" % (digits, estimate.mean)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--server", default=os.environ.get("TAPSIM_SERVER", "127.0.0.1:7070"),
                   help="HOST:PORT of the server's gRPC face (default $TAPSIM_SERVER, then "
                        "127.0.0.1:7070)")
    p.add_argument("--token-file", help="a file whose first line is your token "
                   "(default: the token in $TAPSIM_TOKEN; none for a --no-auth server)")
    p.add_argument("--tls-ca", default=os.environ.get("TAPSIM_TLS_CA", ""),
                   help="PEM CA of the server's certificate: connect over TLS "
                        "(default $TAPSIM_TLS_CA; none: plaintext)")
    p.add_argument("--tls-cert", help="PEM client certificate, for a server with --tls-client-ca")
    p.add_argument("--tls-key", help="its PEM private key")
    p.add_argument("--stubs", default=os.environ.get("TAPSIM_PY_STUBS", ""),
                   help="the folder of the generated tapsim/v1/*_pb2*.py (default "
                        "$TAPSIM_PY_STUBS)")
    p.add_argument("--particles", type=int, default=40)
    p.add_argument("--eps", default="0.5,2", help="epsilon values, comma separated")
    p.add_argument("--equilibrate", type=int, default=2)
    p.add_argument("--average", type=int, default=6)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--timeout", type=float, default=30, help="deadline of each unary call, s")
    args = p.parse_args()
    grpc, sweep_pb2, tapsim_pb2, tapsim_pb2_grpc = load_stubs(args.stubs)

    token = os.environ.get("TAPSIM_TOKEN", "").strip()
    if args.token_file:
        token = read_file(args.token_file, "--token-file").decode().splitlines()[0].strip()
    metadata = [("authorization", "Bearer " + token)] if token else []
    try:
        intensities = [float(e) for e in args.eps.split(",")]
    except ValueError:
        print("grpc_client.py: --eps: '%s' is not a list of numbers" % args.eps, file=sys.stderr)
        return 2

    Spec = sweep_pb2.SweepSpec
    spec = Spec(model=Spec.C, dim=2, particles=args.particles, width=6, boundary=Spec.WALLS,
                intensity_kind=Spec.EPSILON, intensities=intensities,
                equilibrate=args.equilibrate, average=args.average, every=1, seed=args.seed,
                protocol=Spec.INDEPENDENT, label="examples/grpc_client.py")
    stub = tapsim_pb2_grpc.TapSimStub(channel_for(grpc, args))
    try:
        submitted = stub.SubmitSweep(tapsim_pb2.SubmitSweepRequest(spec=spec),
                                     metadata=metadata, timeout=args.timeout)
        run = submitted.run
        print("%s %s (%s)" % ("found" if submitted.existing else "submitted", run.name,
                               sweep_pb2.Run.State.Name(run.state)), file=sys.stderr)

        final = {sweep_pb2.Run.SUCCEEDED, sweep_pb2.Run.FAILED, sweep_pb2.Run.CANCELLED}
        state = run.state
        done, shown = {}, -1
        for event in stub.WatchRun(tapsim_pb2.WatchRunRequest(name=run.name), metadata=metadata):
            kind = event.WhichOneof("event")
            if kind == "snapshot":
                state = event.snapshot.run.state
                for t in event.snapshot.tasks:
                    done[t.task] = t.taps_done
            elif kind == "progress":
                done[event.progress.task] = event.progress.taps_done
                if sum(done.values()) != shown:
                    shown = sum(done.values())
                    print("  %d of %d taps" % (shown, run.taps_total), file=sys.stderr)
            elif kind == "summary":
                print("  point %d finished: phi %.5f" % (event.summary.point,
                                                       event.summary.phi.mean), file=sys.stderr)
            elif kind == "run":
                state = event.run.state
                if event.run.error:
                    print("  error: %s" % event.run.error, file=sys.stderr)
            if state in final:
                break
        print("%s: %s" % (run.name, sweep_pb2.Run.State.Name(state)), file=sys.stderr)

        results = stub.GetResults(tapsim_pb2.GetResultsRequest(name=run.name),
                                  metadata=metadata, timeout=args.timeout)
    except grpc.RpcError as e:
        print("grpc_client.py: %s: %s" % (e.code().name, e.details()), file=sys.stderr)
        return 1

    print("%-5s  %-8s  %-22s  %-9s  %-8s  %-9s  %s" % (
        "point", "epsilon", "phi", "phi_half", "arches", "arch_size", "samples"))
    for s in sorted(results.summaries, key=lambda s: s.point):
        print("%-5d  %-8.4g  %-22s  %-9s  %-8s  %-9s  %d" % (
            s.point, s.epsilon.mean, fmt(s.phi), mean(s.phi_half, 5), mean(s.arches, 3),
            mean(s.mean_arch_size, 3), s.samples))
    return 0 if state == sweep_pb2.Run.SUCCEEDED else 1


if __name__ == "__main__":
    sys.exit(main())
