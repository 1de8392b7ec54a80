#!/usr/bin/env bash
# Soak test of tapsim's durability (issue 7): many small model-C sweeps on a
# real tapsim-server and tapsim-workers on 127.0.0.1 (OS-chosen port, a
# temporary database), with random faults for a set time: a worker SIGKILLed
# (and replaced), a worker SIGSTOPped past its lease then SIGCONTed, the
# server SIGKILLed and restarted on the same database and port. Then every
# run is checked against the same sweep run without faults (`tapsim run`,
# embedded) and a summary is printed. Every process is stopped by its pid.
#
#   tests/soak/soak.sh BUILD_DIR [SECONDS] [SEED]      e.g. build 1800 7
#
# Exit 0 iff every run SUCCEEDED with its samples byte-identical to the
# reference and nothing lost or duplicated.
set -u
build=${1:?usage: soak.sh BUILD_DIR [SECONDS] [SEED]}
duration=${2:-300}
RANDOM=${3:-1}
server_bin=$build/server/tapsim-server
worker_bin=$build/worker/tapsim-worker
cli=$build/client/tapsim
dir=$(mktemp -d "${TMPDIR:-/tmp}/tapsim-soak.XXXXXX")
db=$dir/lab.db
server_pid=
declare -a worker_pids=()
port=0
starts=0

stop_all() {
  for p in "${worker_pids[@]}" $server_pid; do
    kill -CONT "$p" 2>/dev/null
    kill -TERM "$p" 2>/dev/null
  done
  for p in "${worker_pids[@]}" $server_pid; do wait "$p" 2>/dev/null; done
}
trap stop_all EXIT

start_server() {
  starts=$((starts + 1))
  "$server_bin" --db "$db" --listen "127.0.0.1:$port" --port-file "$dir/port$starts" \
    --lease-ttl 2 2>>"$dir/server.err" &
  server_pid=$!
  for _ in $(seq 200); do [ -s "$dir/port$starts" ] && break; sleep 0.05; done
  port=$(cat "$dir/port$starts")
}

start_worker() {  # $1: slot in worker_pids
  "$worker_bin" --server "127.0.0.1:$port" --slots 1 --id "w$1.$RANDOM" \
    --checkpoint-every 0.3 2>>"$dir/worker$1.err" &
  worker_pids[$1]=$!
}

# Sweep k: 2 points, a seed of its own, 30 samples a point.
sweep_flags() {
  echo --model C --particles 40 --width 6 --eps 0.7,1.4 --equilibrate 10 --average 60 \
    --every 2 --seed $((1000 + $1))
}

start_server
for i in 0 1 2; do start_worker $i; done
runs=() faults_wk=0 faults_ws=0 faults_sk=0 k=0
end=$((SECONDS + duration))
while [ $SECONDS -lt $end ]; do
  if [ $((k % 2)) -eq 0 ] || [ ${#runs[@]} -eq 0 ]; then
    r=$("$cli" submit $(sweep_flags $k) --server "127.0.0.1:$port" 2>>"$dir/cli.err" | tail -1)
    case $r in runs/*) runs+=("$r:$k") ;; esac
  fi
  k=$((k + 1))
  sleep "0.$((RANDOM % 10))$((RANDOM % 10))"
  case $((RANDOM % 3)) in
    0) i=$((RANDOM % 3)); kill -KILL "${worker_pids[$i]}"; wait "${worker_pids[$i]}" 2>/dev/null
       start_worker $i; faults_wk=$((faults_wk + 1)) ;;
    1) i=$((RANDOM % 3)); kill -STOP "${worker_pids[$i]}"; sleep 3; kill -CONT "${worker_pids[$i]}"
       faults_ws=$((faults_ws + 1)) ;;
    2) kill -KILL "$server_pid"; wait "$server_pid" 2>/dev/null; start_server
       faults_sk=$((faults_sk + 1)) ;;
  esac
done

# Let every run finish, then compare each with its fault-free reference.
ok=0 bad=0 expected=0
for entry in "${runs[@]}"; do
  run=${entry%%:*} k=${entry##*:}
  timeout 300 "$cli" watch "$run" --server "127.0.0.1:$port" >/dev/null 2>>"$dir/cli.err"
  got=$("$cli" results "$run" --samples --format csv --server "127.0.0.1:$port" 2>>"$dir/cli.err")
  want=$("$cli" run $(sweep_flags $k) --workers 1 --db "$dir/ref$k.db" --samples --format csv \
    2>>"$dir/cli.err")
  rm -f "$dir/ref$k.db"*
  expected=$((expected + 60))
  if [ -n "$got" ] && [ "$got" = "$want" ]; then ok=$((ok + 1)); else
    bad=$((bad + 1)); echo "MISMATCH $run (sweep $k)"; fi
done
stop_all
trap - EXIT
q() { python3 -c "import sqlite3,sys; c=sqlite3.connect('file:$db?mode=ro', uri=True);
print(c.execute(sys.argv[1]).fetchone()[0])" "$1"; }
stored=$(q "SELECT COUNT(*) FROM samples")
distinct=$(q "SELECT COUNT(*) FROM (SELECT DISTINCT run_id, point, tap FROM samples)")
succeeded=$(q "SELECT COUNT(*) FROM runs WHERE state = 3")
lost=$((expected - distinct))
echo "soak: ${duration}s, runs ${#runs[@]} (succeeded $succeeded, equal to reference $ok," \
  "differing $bad); faults: worker SIGKILL $faults_wk, worker SIGSTOP $faults_ws," \
  "server SIGKILL $faults_sk; samples expected $expected, stored $stored," \
  "lost $lost, duplicated $((stored - distinct))"
if [ "$bad" -eq 0 ] && [ "$lost" -eq 0 ] && [ "$stored" -eq "$distinct" ] &&
  [ "$succeeded" -eq "${#runs[@]}" ]; then
  rm -rf "$dir"
else
  echo "soak: FAILED; logs and database in $dir"
  exit 1
fi
