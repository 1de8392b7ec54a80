#!/usr/bin/env bash
# Soak test of tapsim's durability (issue 7): many small model-C sweeps on a
# real tapsim-server and three tapsim-workers on 127.0.0.1 (OS-chosen port, a
# temporary database), with random faults for a set time:
#   worker SIGKILL        killed mid-task, replaced by a new worker
#   worker SIGSTOP        stopped 3 s, past its 2-s lease, then SIGCONTed
#   worker SIGTERM        graceful stop (checkpoint, release), replaced
#   worker SIGUSR1        Slurm-style preemption, the same, replaced
#   server SIGKILL        killed, restarted on the same database and port
#   server SIGTERM        drained (workers checkpoint and release), restarted
# Then every run is watched to its end (a run that FAILED at a retry limit is
# retried with `tapsim retry` and counted), and its samples are compared with
# the same sweep run once without faults (`tapsim run`, embedded). The sweeps
# are a few fixed specs submitted again and again (--force), so each
# reference is computed once. Every process is stopped by its pid.
#
#   tests/soak/soak.sh BIN [SECONDS] [SEED]      e.g. tests/soak/soak.sh build 1800 7
#
# BIN is a build directory (server/tapsim-server, worker/tapsim-worker,
# client/tapsim) or a directory holding those three binaries (a copy, so that
# a rebuild cannot change them under a long soak).
#
# Prints the runs, the faults injected by kind, and the samples expected,
# stored, lost and duplicated. Exit 0 iff every run SUCCEEDED with its samples
# byte-identical to its reference, nothing was lost or duplicated, and every
# gracefully stopped process exited 0.
set -u
bin=${1:?usage: soak.sh BIN [SECONDS] [SEED]}
duration=${2:-300}
seed=${3:-1}
RANDOM=$seed
if [ -x "$bin/tapsim-server" ]; then
  server_bin=$bin/tapsim-server worker_bin=$bin/tapsim-worker cli=$bin/tapsim
else
  server_bin=$bin/server/tapsim-server worker_bin=$bin/worker/tapsim-worker cli=$bin/client/tapsim
fi
for b in "$server_bin" "$worker_bin" "$cli"; do
  [ -x "$b" ] || { echo "soak: $b: not an executable" >&2; exit 2; }
done
dir=$(mktemp -d "${TMPDIR:-/tmp}/tapsim-soak.XXXXXX")
db=$dir/lab.db
server_pid=
declare -a worker_pids=()
port=0
starts=0
anomalies=0  # a graceful stop that did not exit 0 within its bound

log() { echo "$(date -u +%H:%M:%S) $*" >>"$dir/soak.log"; }

stop_all() {
  for p in "${worker_pids[@]}" $server_pid; do
    kill -CONT "$p" 2>/dev/null
    kill -TERM "$p" 2>/dev/null
  done
  for p in "${worker_pids[@]}" $server_pid; do wait "$p" 2>/dev/null; done
}
trap stop_all EXIT

# Waits up to $2 seconds for pid $1 (a child) to exit; its exit status, or 255
# (then SIGKILLed) if it did not.
wait_exit() {
  local pid=$1 bound=$2 i
  for ((i = 0; i < bound * 20; i++)); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
  done
  if kill -0 "$pid" 2>/dev/null; then
    kill -KILL "$pid"; wait "$pid" 2>/dev/null; return 255
  fi
  wait "$pid"
}

start_server() {
  starts=$((starts + 1))
  "$server_bin" --db "$db" --listen "127.0.0.1:$port" --port-file "$dir/port$starts" \
    --lease-ttl 2 --drain-timeout 10 --no-auth 2>>"$dir/server.err" &
  server_pid=$!
  for _ in $(seq 400); do [ -s "$dir/port$starts" ] && break; sleep 0.05; done
  port=$(cat "$dir/port$starts")
}

start_worker() {  # $1: slot in worker_pids
  local id="w$1.$RANDOM" i
  "$worker_bin" --server "127.0.0.1:$port" --slots 1 --id "$id" \
    --checkpoint-every 0.3 --max-backoff 1 2>>"$dir/worker$1.err" &
  worker_pids[$1]=$!
  # Its startup line comes once it handles SIGTERM and SIGUSR1 (before that
  # they would kill it, as they would any process still loading).
  for ((i = 0; i < 200; i++)); do
    grep -q "tapsim-worker: $id, 1 slot" "$dir/worker$1.err" 2>/dev/null && break
    sleep 0.05
  done
}

# Spec s of a few fixed ones: 2 points, a seed of its own, 30 samples a point.
kSpecs=4
kSamplesPerRun=60
spec_flags() {
  echo --model C --particles 40 --width 6 --eps 0.7,1.4 --equilibrate 10 --average 60 \
    --every 2 --seed $((1000 + $1))
}

cli() { "$cli" "$@" --server "127.0.0.1:$port" 2>>"$dir/cli.err"; }

start_server
for i in 0 1 2; do start_worker $i; done
declare -A faults=()
kinds=("worker SIGKILL" "worker SIGSTOP" "worker SIGTERM" "worker SIGUSR1" "server SIGKILL"
  "server SIGTERM")
for kind in "${kinds[@]}"; do faults[$kind]=0; done
runs=() k=0
t0=$SECONDS
end=$((SECONDS + duration))
while [ $SECONDS -lt $end ]; do
  if [ $((k % 2)) -eq 0 ] || [ ${#runs[@]} -eq 0 ]; then
    s=$((RANDOM % kSpecs))
    r=$(cli submit $(spec_flags $s) --force | tail -1)
    case $r in runs/*) runs+=("$r:$s") ;; *) log "submit failed: $r" ;; esac
  fi
  k=$((k + 1))
  sleep "0.$((RANDOM % 10))$((RANDOM % 10))"
  # Server faults are rarer: each costs a restart.
  roll=$((RANDOM % 10))
  i=$((RANDOM % 3))
  if [ $roll -le 1 ]; then kind="worker SIGKILL"
  elif [ $roll -le 3 ]; then kind="worker SIGSTOP"
  elif [ $roll -le 4 ]; then kind="worker SIGTERM"
  elif [ $roll -le 5 ]; then kind="worker SIGUSR1"
  elif [ $roll -le 7 ]; then kind="server SIGKILL"
  else kind="server SIGTERM"
  fi
  faults[$kind]=$((faults[$kind] + 1))
  log "$kind (worker slot $i if a worker)"
  case $kind in
    "worker SIGKILL")
      kill -KILL "${worker_pids[$i]}"; wait "${worker_pids[$i]}" 2>/dev/null; start_worker $i ;;
    "worker SIGSTOP")
      kill -STOP "${worker_pids[$i]}"; sleep 3; kill -CONT "${worker_pids[$i]}" ;;
    "worker SIGTERM" | "worker SIGUSR1")
      kill "-${kind#worker SIG}" "${worker_pids[$i]}"
      wait_exit "${worker_pids[$i]}" 20; rc=$?
      if [ $rc -ne 0 ]; then anomalies=$((anomalies + 1)); log "worker $i: $kind: exit $rc"; fi
      start_worker $i ;;
    "server SIGKILL")
      kill -KILL "$server_pid"; wait "$server_pid" 2>/dev/null; start_server ;;
    "server SIGTERM")
      kill -TERM "$server_pid"
      wait_exit "$server_pid" 30; rc=$?
      if [ $rc -ne 0 ]; then anomalies=$((anomalies + 1)); log "server: SIGTERM: exit $rc"; fi
      start_server ;;
  esac
done
fault_seconds=$((SECONDS - t0))

# The reference of each spec, once.
for ((s = 0; s < kSpecs; s++)); do
  "$cli" run $(spec_flags $s) --workers 1 --db "$dir/ref$s.db" --samples --format csv \
    >"$dir/ref$s.csv" 2>>"$dir/cli.err"
  rm -f "$dir/ref$s.db"*
done

# Every run to its end; a run FAILED at a retry limit is retried (at most 5 times).
ok=0 bad=0 retried=0 never=0 expected=0
for entry in "${runs[@]}"; do
  run=${entry%%:*} s=${entry##*:}
  expected=$((expected + kSamplesPerRun))
  state=
  for attempt in 0 1 2 3 4 5; do
    timeout 300 "$cli" watch "$run" --server "127.0.0.1:$port" >/dev/null 2>>"$dir/cli.err"
    state=$(cli status "$run" --format csv | tail -1 | cut -d, -f3)
    [ "$state" = FAILED ] && [ $attempt -lt 5 ] || break
    [ $attempt -eq 0 ] && retried=$((retried + 1))
    log "$run FAILED: $(cli status "$run" | grep error); retrying"
    cli retry "$run" >/dev/null
  done
  if [ "$state" != SUCCEEDED ]; then
    never=$((never + 1)); echo "NEVER COMPLETED $run (spec $s): $state"; continue
  fi
  if cli results "$run" --samples --format csv | cmp -s - "$dir/ref$s.csv" &&
    [ -s "$dir/ref$s.csv" ]; then
    ok=$((ok + 1))
  else
    bad=$((bad + 1)); echo "MISMATCH $run (spec $s)"
  fi
done
stop_all
trap - EXIT
q() { python3 -c "import sqlite3,sys; c=sqlite3.connect('file:$db?mode=ro', uri=True);
print(c.execute(sys.argv[1]).fetchone()[0])" "$1"; }
stored=$(q "SELECT COUNT(*) FROM samples")
distinct=$(q "SELECT COUNT(*) FROM (SELECT DISTINCT run_id, point, tap FROM samples)")
succeeded=$(q "SELECT COUNT(*) FROM runs WHERE state = 3")
max_attempt=$(q "SELECT COALESCE(MAX(attempt), 0) FROM tasks")
lost=$((expected - distinct))
duplicated=$((stored - distinct))
total_faults=0 by_kind=
for kind in "${kinds[@]}"; do
  total_faults=$((total_faults + faults[$kind]))
  by_kind="$by_kind${by_kind:+, }$kind ${faults[$kind]}"
done
echo "soak: ${fault_seconds} s of random faults, seed $seed, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "runs: ${#runs[@]} (succeeded $succeeded; failed at a retry limit, then retried:" \
  "$retried; never completed: $never; equal to the reference: $ok, differing: $bad)"
echo "faults injected: $total_faults ($by_kind)"
echo "graceful stops that did not exit 0: $anomalies; highest task attempt: $max_attempt"
echo "samples expected: $expected"
echo "samples stored: $stored"
echo "samples lost: $lost"
echo "samples duplicated: $duplicated"
if [ "$bad" -eq 0 ] && [ "$lost" -eq 0 ] && [ "$duplicated" -eq 0 ] && [ "$never" -eq 0 ] &&
  [ "$anomalies" -eq 0 ] && [ "$succeeded" -eq "${#runs[@]}" ]; then
  echo "soak: PASSED"
  rm -rf "$dir"
else
  echo "soak: FAILED; logs and database in $dir"
  exit 1
fi
