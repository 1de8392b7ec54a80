#!/usr/bin/env python3
"""A tapping sweep over gRPC from Python: submit, watch, results, packings.

Runs on Debian's own packages: python3-grpcio, python3-protobuf, and stubs
made by python3-grpc-tools (its bundled protoc compiles tapsim's protos):

    python3 -m grpc_tools.protoc -I proto --python_out=stubs --grpc_python_out=stubs proto/tapsim/v1/*.proto

(the build does the same into build/examples/python). Then, against a server:

    examples/grpc_sweep.py --stubs stubs --server 127.0.0.1:7070 --token-file token \\
        --eps 0.5,1,2 --packings beds

It submits a small model-C sweep of disks, follows WatchRun (progress on
stderr), fetches the results (the whole run, then each point on its own, as
a point filter is asked for: GetResultsRequest.point is a wrapper,
google.protobuf.Int32Value), and prints one row per point: epsilon, phi and
its standard error ("n/a" where too few taps carry one), the blocks of the
error and whether it converged, and the samples. With --packings DIR each
point's final packing is written as DIR/point-K.xyz (extended XYZ; ase.io.read
reads it). Exit status: 0 when the run succeeded, 1 when it did not, 2 for
bad input.
"""

import argparse
import math
import os
import sys


def load_stubs(stubs_dir):
    """The generated modules, from --stubs (or $TAPSIM_PY_STUBS)."""
    if stubs_dir:
        sys.path.insert(0, stubs_dir)
    try:
        import grpc  # noqa: F401  (Debian: python3-grpcio)
        from google.protobuf import wrappers_pb2
        from tapsim.v1 import sweep_pb2, tapsim_pb2, tapsim_pb2_grpc
    except ImportError as e:
        raise SystemExit(
            "grpc_sweep.py: %s\n(install python3-grpcio and python3-grpc-tools, make the stubs "
            "with `python3 -m grpc_tools.protoc -I proto --python_out=stubs "
            "--grpc_python_out=stubs proto/tapsim/v1/*.proto`, then give --stubs stubs)" % e)
    return grpc, wrappers_pb2, sweep_pb2, tapsim_pb2, tapsim_pb2_grpc


def bad_input(message):
    print("grpc_sweep.py: " + message, file=sys.stderr)
    sys.exit(2)


def phi_text(estimate):
    if math.isnan(estimate.err):
        return "%.5f +- n/a" % estimate.mean
    return "%.5f +- %.5f" % (estimate.mean, estimate.err)


def watch(stub, tapsim_pb2, sweep_pb2, run, metadata):
    """Follows the run to a final state; returns it."""
    final = {sweep_pb2.Run.SUCCEEDED, sweep_pb2.Run.FAILED, sweep_pb2.Run.CANCELLED}
    state, done, shown = run.state, {}, -1
    for event in stub.WatchRun(tapsim_pb2.WatchRunRequest(name=run.name), metadata=metadata):
        kind = event.WhichOneof("event")
        if kind == "snapshot":
            state = event.snapshot.run.state
            for t in event.snapshot.tasks:
                done[t.task] = t.taps_done
        elif kind == "progress":
            done[event.progress.task] = event.progress.taps_done
        elif kind == "summary":
            print("  point %d finished" % event.summary.point, file=sys.stderr)
        elif kind == "run":
            state = event.run.state
        if sum(done.values()) != shown:
            shown = sum(done.values())
            print("  %d of %d taps" % (shown, run.taps_total), file=sys.stderr)
        if state in final:
            return state
    return state


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--server", default=os.environ.get("TAPSIM_SERVER", "127.0.0.1:7070"))
    p.add_argument("--token-file", help="a file whose first line is your token "
                   "(default $TAPSIM_TOKEN; none for a --no-auth server)")
    p.add_argument("--stubs", default=os.environ.get("TAPSIM_PY_STUBS", ""),
                   help="the folder holding tapsim/v1/*_pb2*.py")
    p.add_argument("--particles", type=int, default=40)
    p.add_argument("--eps", default="0.5,2", help="epsilon values, comma separated")
    p.add_argument("--equilibrate", type=int, default=2)
    p.add_argument("--average", type=int, default=16)
    p.add_argument("--every", type=int, default=1)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a model parameter (names and units: the params field of "
                        "proto/tapsim/v1/sweep.proto)")
    p.add_argument("--packings", metavar="DIR", help="write DIR/point-K.xyz for each point")
    p.add_argument("--timeout", type=float, default=30, help="deadline of each unary call, s")
    args = p.parse_args()
    grpc, wrappers_pb2, sweep_pb2, tapsim_pb2, tapsim_pb2_grpc = load_stubs(args.stubs)

    token = os.environ.get("TAPSIM_TOKEN", "").strip()
    if args.token_file:
        try:
            with open(args.token_file) as f:
                token = f.readline().strip()
        except OSError as e:
            bad_input("--token-file %s: %s" % (args.token_file, e.strerror))
    metadata = [("authorization", "Bearer " + token)] if token else []
    try:
        intensities = [float(e) for e in args.eps.split(",")]
        params = {k: float(v) for k, v in (kv.split("=", 1) for kv in args.param)}
    except ValueError:
        bad_input("--eps or --param: not numbers (--eps 0.5,2 --param step_xy=0.02)")
    if args.packings:
        os.makedirs(args.packings, exist_ok=True)

    Spec = sweep_pb2.SweepSpec
    spec = Spec(model=Spec.C, dim=2, particles=args.particles, width=6, boundary=Spec.WALLS,
                intensity_kind=Spec.EPSILON, intensities=intensities, params=params,
                equilibrate=args.equilibrate, average=args.average, every=args.every,
                seed=args.seed, protocol=Spec.INDEPENDENT, label="examples/grpc_sweep.py")
    stub = tapsim_pb2_grpc.TapSimStub(grpc.insecure_channel(args.server))
    try:
        submitted = stub.SubmitSweep(tapsim_pb2.SubmitSweepRequest(spec=spec),
                                     metadata=metadata, timeout=args.timeout)
        run = submitted.run
        print("%s %s" % ("found" if submitted.existing else "submitted", run.name),
              file=sys.stderr)
        state = watch(stub, tapsim_pb2, sweep_pb2, run, metadata)
        print("%s: %s" % (run.name, sweep_pb2.Run.State.Name(state)), file=sys.stderr)

        results = stub.GetResults(tapsim_pb2.GetResultsRequest(name=run.name),
                                  metadata=metadata, timeout=args.timeout)
        summaries = sorted(results.summaries, key=lambda s: s.point)
        # One point alone: the filter is set by giving the wrapper a value.
        for s in summaries:
            one = stub.GetResults(
                tapsim_pb2.GetResultsRequest(name=run.name, include_samples=True,
                                             point=wrappers_pb2.Int32Value(value=s.point)),
                metadata=metadata, timeout=args.timeout)
            taps = {x.point for x in one.samples}
            if taps != {s.point} or [x.point for x in one.summaries] != [s.point]:
                print("grpc_sweep.py: point %d: the filter returned points %s" %
                      (s.point, sorted(taps)), file=sys.stderr)
                return 1
            if args.packings:
                packing = stub.GetPacking(tapsim_pb2.GetPackingRequest(name=run.name,
                                                                       point=s.point),
                                          metadata=metadata, timeout=args.timeout)
                path = os.path.join(args.packings, "point-%d.xyz" % s.point)
                with open(path, "w") as f:
                    f.write(packing.data)
                print("wrote %s" % path, file=sys.stderr)
    except grpc.RpcError as e:
        print("grpc_sweep.py: %s: %s" % (e.code().name, e.details()), file=sys.stderr)
        return 1

    print("%-5s  %-8s  %-20s  %-6s  %-9s  %s" % (
        "point", "epsilon", "phi", "blocks", "converged", "samples"))
    for s in summaries:
        print("%-5d  %-8.4g  %-20s  %-6d  %-9s  %d" % (
            s.point, s.epsilon.mean, phi_text(s.phi), s.phi.blocks,
            "yes" if s.phi.converged else "no", s.samples))
    return 0 if state == sweep_pb2.Run.SUCCEEDED else 1


if __name__ == "__main__":
    sys.exit(main())
