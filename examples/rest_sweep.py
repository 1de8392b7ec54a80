#!/usr/bin/env python3
"""Submit a tapping sweep to a tapsim server over REST, watch it, fetch its data.

Python's standard library only. Start a server with the REST face first,
and make yourself a token (the last line `token create` prints):

    build/server/tapsim-server token create --db lab.db --user "$USER" --role submitter \
        | tail -n 1 > token && chmod 600 token
    build/server/tapsim-server --db lab.db --http 127.0.0.1:8080 --embedded-workers 2 &
    examples/rest_sweep.py --url http://127.0.0.1:8080 --token-file token --out results

(--tls-ca CA.pem for a server that serves HTTPS; no token for one run with
--no-auth.)
It submits a small model-C sweep of disks (or the spec in --spec FILE.json, a
SweepSpec in protobuf's JSON mapping), follows the run's server-sent events
(progress on stderr), and when it has finished writes the per-point summary
(points.csv), every measured tap (samples.csv), the run (run.json) and the
final packing of each point (point-K.xyz) into --out, then prints phi
against epsilon. Exit status: 0 when the run succeeded, 1 otherwise.
"""

import argparse
import csv
import io
import json
import os
import ssl
import sys
import urllib.error
import urllib.request


def request(url, method="GET", body=None, token=None, context=None):
    """The decoded reply of one call; an API error raises SystemExit with its message."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method)
    req.add_header("Content-Type", "application/json")
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=60, context=context) as reply:
            return reply.read().decode()
    except urllib.error.HTTPError as e:
        detail = e.read().decode()
        try:
            err = json.loads(detail)["error"]
            detail = "%s: %s" % (err["status"], err["message"])
        except (ValueError, KeyError):
            pass
        raise SystemExit("%s %s: HTTP %d: %s" % (method, url, e.code, detail))


def events(url, token=None, context=None):
    """The run's server-sent events, as (name, data) pairs, until the stream ends."""
    req = urllib.request.Request(url, headers={"Accept": "text/event-stream"})
    if token:
        req.add_header("Authorization", "Bearer " + token)
    with urllib.request.urlopen(req, timeout=300, context=context) as stream:
        name, data = "message", []
        for raw in stream:
            line = raw.decode().rstrip("\n")
            if line == "":
                if data:
                    yield name, json.loads("\n".join(data))
                name, data = "message", []
            elif line.startswith(":"):
                continue  # a keepalive comment
            elif line.startswith("event: "):
                name = line[len("event: "):]
            elif line.startswith("data: "):
                data.append(line[len("data: "):])


def default_spec(args):
    return {
        "model": "C", "dim": 2, "particles": args.particles, "width": 6,
        "boundary": "WALLS", "intensityKind": "EPSILON",
        "intensities": [float(e) for e in args.eps.split(",")],
        "equilibrate": args.equilibrate, "average": args.average, "every": 1,
        "seed": str(args.seed), "protocol": "INDEPENDENT",
        "label": "examples/rest_sweep.py",
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--url", default="http://127.0.0.1:8080", help="the server's --http address")
    p.add_argument("--spec", help="a SweepSpec as JSON (instead of the small default sweep)")
    p.add_argument("--particles", type=int, default=60)
    p.add_argument("--eps", default="0.5,1,2", help="epsilon values, comma separated")
    p.add_argument("--equilibrate", type=int, default=5)
    p.add_argument("--average", type=int, default=20)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--token-file", help="a file whose first line is your token "
                   "(default: the token in $TAPSIM_TOKEN; none for a --no-auth server)")
    p.add_argument("--tls-ca", default=os.environ.get("TAPSIM_TLS_CA", ""),
                   help="PEM CA of the server's HTTPS certificate (default $TAPSIM_TLS_CA)")
    p.add_argument("--out", default="rest-sweep", help="folder for the files")
    args = p.parse_args()
    base = args.url.rstrip("/")

    spec = json.load(open(args.spec)) if args.spec else default_spec(args)
    token = os.environ.get("TAPSIM_TOKEN", "").strip()
    if args.token_file:
        with open(args.token_file) as f:
            token = f.readline().strip()
    context = ssl.create_default_context(cafile=args.tls_ca) if args.tls_ca else None
    call = lambda url, method="GET", body=None: request(url, method, body, token, context)
    submitted = json.loads(call(base + "/v1/runs", "POST", {"spec": spec}))
    run = submitted["run"]
    name = run["name"]  # "runs/N"
    print("%s %s (%s)" % ("found" if submitted.get("existing") else "submitted", name,
                           run["state"]), file=sys.stderr)

    state = run["state"]
    total = int(run.get("tapsTotal", "0"))
    done, shown = {}, -1
    for event, data in events("%s/v1/%s:watch" % (base, name), token, context):
        if event == "snapshot":
            for t in data["snapshot"].get("tasks", []):
                done[t["task"]] = int(t.get("tapsDone", "0"))
        elif event == "progress":
            t = data["progress"]
            done[t["task"]] = int(t.get("tapsDone", "0"))
            if sum(done.values()) != shown:
                shown = sum(done.values())
                print("  %d of %d taps" % (shown, total), file=sys.stderr)
        elif event == "summary":
            s = data["summary"]
            print("  point %d finished: phi %.5f" % (s["point"], s["phi"]["mean"]), file=sys.stderr)
        elif event == "run":
            state = data["run"]["state"]
        elif event == "error":
            raise SystemExit("watch: %s" % data["error"]["message"])
    print("%s: %s" % (name, state), file=sys.stderr)

    os.makedirs(args.out, exist_ok=True)
    points_csv = call("%s/v1/%s/points?format=csv" % (base, name))
    files = {
        "points.csv": points_csv,
        "samples.csv": call("%s/v1/%s/samples?format=csv" % (base, name)),
        "run.json": call("%s/v1/%s" % (base, name)),
    }
    rows = list(csv.DictReader(io.StringIO(points_csv)))
    for row in rows:
        files["point-%s.xyz" % row["point"]] = call(
            "%s/v1/%s/packings/%s" % (base, name, row["point"]))
    for file_name, text in files.items():
        with open(os.path.join(args.out, file_name), "w") as f:
            f.write(text)
    print("wrote %s into %s" % (", ".join(sorted(files)), args.out), file=sys.stderr)

    print("%-8s  %-22s  %s" % ("epsilon", "phi", "samples"))
    for row in rows:
        # An empty phi_err: too few measured taps carry an error bar.
        err = "%.5f" % float(row["phi_err"]) if row["phi_err"] else "n/a    "
        print("%-8.4g  %.5f +- %s     %s" % (float(row["epsilon"]), float(row["phi"]), err,
                                          row["samples"]))
    return 0 if state == "SUCCEEDED" else 1


if __name__ == "__main__":
    sys.exit(main())
