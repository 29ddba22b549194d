#!/usr/bin/env bash
# Chaos: SIGKILL the service mid-job again and again, restart it, and check that no job
# is lost and none is run to a stored result twice; then a concurrent submit storm with
# one kill in the middle, retried by the clients with their Idempotency-Keys; then (with
# PostgreSQL) a 40-point sweep split in parts over two `shipevac worker` processes, one
# of them SIGKILLed mid-part again and again and restarted.
#
#   cargo build --release && bash tools/chaos.sh
#   bash tools/with-postgres.sh bash tools/chaos.sh               # all three phases
#   PHASES=workers bash tools/with-postgres.sh bash tools/chaos.sh
#
# Knobs (environment): PHASES ("kills storm workers"), KILLS (20), JOBS (12), STORM (200),
# REPS (6), WORKER_KILLS (20). Phases 1-2 run on 127.0.0.1 with a temporary SQLite file,
# phase 3 on a fresh database of the PostgreSQL at SHIPEVAC_TEST_PG (skipped without
# one); the script stops by itself. Prints the figures and exits non-zero on a lost or
# duplicated job.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${SHIPEVAC_BIN:-$ROOT/target/release/shipevac}"
KILLS="${KILLS:-20}"
JOBS="${JOBS:-12}"
STORM="${STORM:-200}"
REPS="${REPS:-6}"
PHASES="${PHASES:-kills storm workers}"
WORKER_KILLS="${WORKER_KILLS:-20}"
TMP="$(mktemp -d)"
DB="$TMP/chaos.db"
PID=""
WORKER_PIDS=()
cleanup() {
  [ -n "$PID" ] && kill -KILL "$PID" 2>/dev/null || true
  for p in "${WORKER_PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$TMP"
}
trap cleanup EXIT

# One port for every restart (clients keep their address, as behind a load balancer).
PORT="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
BASE="http://127.0.0.1:$PORT"

start() {
  # A short lease so a killed run's job is taken again soon; many attempts allowed (the
  # kills are on purpose: the poison-job limit would otherwise fail a job killed 3 times).
  "$BIN" serve --addr "127.0.0.1:$PORT" --workers 2 --lease-secs 1 --poll-secs 0.2 \
    --max-attempts 1000 --db "$DB" >"$TMP/out" 2>>"$TMP/server.log" &
  PID=$!
  for _ in $(seq 1 200); do
    grep -q '^shipevac: listening on ' "$TMP/out" && return 0
    sleep 0.05
  done
  echo "chaos: the service did not start" >&2
  exit 1
}

kill9() {
  kill -KILL "$PID" 2>/dev/null || true
  wait "$PID" 2>/dev/null || true
  PID=""
}

scenario() { # name replications people
  python3 - "$ROOT/examples/verification/imo-04.json" "$1" "$2" "$3" <<'EOF'
import json, sys
sc = json.load(open(sys.argv[1]))
sc["name"], sc["replications"] = sys.argv[2], int(sys.argv[3])
sc["population"]["groups"][0]["count"] = int(sys.argv[4])
print(json.dumps(sc))
EOF
}

submit() { # key name [replications people] -> prints the HTTP status
  local code
  code="$(scenario "$2" "${3:-$REPS}" "${4:-100}" | curl -s -o /dev/null -w '%{http_code}' -m 30 \
    -X POST "$BASE/api/v1/scenarios" -H 'content-type: application/json' \
    -H "Idempotency-Key: $1" --data-binary @-)" || true
  echo "${code:-000}"
}

sql() { python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); print(*c.execute(sys.argv[2]).fetchone())" "$DB" "$1"; }

wait_all_final() { # total jobs expected
  local deadline=$((SECONDS + 600))
  while :; do
    local open
    open="$(sql "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')")"
    [ "$open" = 0 ] && break
    [ $SECONDS -gt $deadline ] && { echo "chaos: jobs still open after 600 s" >&2; exit 1; }
    sleep 0.5
  done
}

report() { # phase expected-jobs
  local jobs done results dup attempts
  jobs="$(sql "SELECT COUNT(*) FROM jobs")"
  done="$(sql "SELECT COUNT(*) FROM jobs WHERE status = 'done'")"
  results="$(sql "SELECT COUNT(*) FROM results")"
  dup="$(sql "SELECT COUNT(*) FROM (SELECT job_id FROM job_attempts WHERE outcome = 'done' GROUP BY job_id HAVING COUNT(*) > 1)")"
  attempts="$(sql "SELECT COUNT(*) FROM job_attempts")"
  echo "$1: jobs $jobs (expected $2), done $done, results $results, jobs done twice $dup, attempts $attempts"
  if [ "$jobs" != "$2" ] || [ "$done" != "$2" ] || [ "$results" != "$2" ] || [ "$dup" != 0 ]; then
    echo "chaos: FAILED ($1): lost or duplicated jobs" >&2
    exit 1
  fi
}

phase() { [[ " $PHASES " == *" $1 "* ]]; }

# ---- 1: KILLS SIGKILLs mid-job, with restarts.
EXPECT=0
if phase kills; then
t0=$SECONDS
start
for i in $(seq 1 "$JOBS"); do
  [ "$(submit "chaos-$i" "chaos $i")" = 202 ] || { echo "chaos: submit $i refused" >&2; exit 1; }
done
killed_running=0
for k in $(seq 1 "$KILLS"); do
  # Wait until a job runs, let it get into its replications, then pull the plug.
  for _ in $(seq 1 200); do
    [ "$(sql "SELECT COUNT(*) FROM jobs WHERE status = 'running'")" != 0 ] && break
    [ "$(sql "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')")" = 0 ] && break
    sleep 0.05
  done
  sleep "0.$((RANDOM % 9 + 1))"
  running="$(sql "SELECT COUNT(*) FROM jobs WHERE status = 'running'")"
  killed_running=$((killed_running + running))
  kill9
  start
done
wait_all_final
kill9
report "kills ($KILLS SIGKILLs, $killed_running running jobs killed, $((SECONDS - t0)) s)" "$JOBS"
EXPECT=$JOBS
fi

# ---- 2: a submit storm of STORM concurrent requests, one SIGKILL in the middle; clients
# retry whatever did not get its 202, with the same Idempotency-Key.
if phase storm; then
t0=$SECONDS
start
export -f submit scenario
export BASE ROOT REPS
seq 1 "$STORM" | xargs -P 16 -I{} bash -c 'echo "{} $(submit storm-{} "storm {}" 1 10)"' >"$TMP/storm1" &
STORMER=$!
sleep 1.5
kill9
wait "$STORMER" || true
start
retried=0
while read -r n code; do
  if [ "$code" != 202 ]; then
    retried=$((retried + 1))
    until [ "$(submit "storm-$n" "storm $n" 1 10)" = 202 ]; do sleep 0.2; done
  fi
done <"$TMP/storm1"
wait_all_final
kill9
report "storm ($STORM concurrent submissions, 1 SIGKILL, $retried retried, $((SECONDS - t0)) s)" "$((EXPECT + STORM))"
fi

# ---- 3: a sweep's parts over two worker processes on PostgreSQL, WORKER_KILLS SIGKILLs of
# a worker in the middle of a part, each followed by a restart of that worker.
if phase workers; then
if [ -z "${SHIPEVAC_TEST_PG:-}" ]; then
  echo "workers: skipped (no SHIPEVAC_TEST_PG; run under tools/with-postgres.sh)"
else
  PSQL="$(ls /usr/lib/postgresql/*/bin/psql 2>/dev/null | head -n1)"; PSQL="${PSQL:-psql}"
  PGDB="chaos_$RANDOM$RANDOM"
  "$PSQL" "$SHIPEVAC_TEST_PG" -qc "CREATE DATABASE $PGDB"
  PG="${SHIPEVAC_TEST_PG%/*}/$PGDB"
  q() { "$PSQL" "$PG" -tAc "$1"; }
  declare -A WPID
  wstart() { # name
    "$BIN" worker --db "$PG" --threads 1 --name "$1" --lease-secs 1 --poll-secs 0.2 \
      --max-attempts 1000 >"$TMP/$1.out" 2>>"$TMP/$1.log" &
    WPID[$1]=$!
    WORKER_PIDS+=($!)
    for _ in $(seq 1 200); do grep -q 'ready' "$TMP/$1.out" && return 0; sleep 0.05; done
    echo "chaos: worker $1 did not start" >&2; exit 1
  }
  "$BIN" serve --addr "127.0.0.1:$PORT" --workers 0 --db "$PG" >"$TMP/out" 2>>"$TMP/server.log" &
  PID=$!
  for _ in $(seq 1 200); do grep -q '^shipevac: listening on ' "$TMP/out" && break; sleep 0.05; done
  t0=$SECONDS
  # 5 speeds × 8 headings of the IMO test-4 room, 30 people, 3 runs: 40 parts.
  python3 - "$ROOT/examples/verification/imo-04.json" >"$TMP/sweep.json" <<'EOF'
import json, sys
sc = json.load(open(sys.argv[1]))
sc["replications"], sc["time_limit_s"] = 3, 120
sc["population"]["groups"][0]["count"] = 30
print(json.dumps({"name": "chaos sweep", "scenario": sc, "sea_points": [6],
                  "speeds_kn": [0, 5, 10, 15, 20],
                  "headings_deg": [0, 30, 60, 90, 120, 150, 180, 210]}))
EOF
  curl -s -o /dev/null -X POST "$BASE/api/v1/sweeps" -H 'content-type: application/json' \
    --data-binary @"$TMP/sweep.json"
  wstart wa
  wstart wb
  killed_mid=0
  for k in $(seq 1 "$WORKER_KILLS"); do
    w=$([ $((k % 2)) = 0 ] && echo wa || echo wb)
    # Wait until this worker holds a part, let it get into its runs, then pull its plug.
    running="SELECT COUNT(*) FROM jobs WHERE status = 'running' AND worker = '$w' AND parent_id IS NOT NULL AND lease_until_ms > now_ms()"
    for _ in $(seq 1 400); do
      [ "$(q "$running")" != 0 ] && break
      sleep 0.05
    done
    sleep "0.$((RANDOM % 5 + 1))"
    killed_mid=$((killed_mid + $(q "$running")))
    kill -KILL "${WPID[$w]}" 2>/dev/null || true
    wait "${WPID[$w]}" 2>/dev/null || true
    wstart "$w"
  done
  deadline=$((SECONDS + 900))
  until [ "$(q "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')")" = 0 ]; do
    [ $SECONDS -gt $deadline ] && { echo "chaos: sweep still open after 900 s" >&2; exit 1; }
    sleep 0.5
  done
  parts="$(q "SELECT COUNT(*) FROM jobs WHERE parent_id IS NOT NULL")"
  pdone="$(q "SELECT COUNT(*) FROM jobs WHERE parent_id IS NOT NULL AND status = 'done'")"
  presults="$(q "SELECT COUNT(*) FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.parent_id IS NOT NULL")"
  dup="$(q "SELECT COUNT(*) FROM (SELECT job_id FROM job_attempts WHERE outcome = 'done' GROUP BY job_id HAVING COUNT(*) > 1) d")"
  lost="$(q "SELECT COUNT(*) FROM job_attempts a JOIN jobs j ON j.id = a.job_id WHERE j.parent_id IS NOT NULL AND a.outcome IS NULL")"
  qdone="$(q "SELECT COUNT(*) FROM jobs WHERE parent_id IS NULL AND status = 'done'")"
  per_worker="$(q "SELECT string_agg(worker || ' ' || n, ', ' ORDER BY worker) FROM (SELECT a.worker, COUNT(*) n FROM job_attempts a JOIN jobs j ON j.id = a.job_id WHERE j.parent_id IS NOT NULL AND a.outcome = 'done' GROUP BY a.worker) w")"
  echo "workers ($WORKER_KILLS worker SIGKILLs, $killed_mid running parts killed, $((SECONDS - t0)) s): parts $parts (expected 40), done $pdone, results $presults, jobs done twice $dup, part attempts lost with their worker $lost, question done $qdone; parts done per worker: $per_worker"
  kill9
  kill -KILL "${WPID[wa]}" "${WPID[wb]}" 2>/dev/null || true
  if [ "$parts" != 40 ] || [ "$pdone" != 40 ] || [ "$presults" != 40 ] || [ "$dup" != 0 ] || [ "$qdone" != 1 ]; then
    echo "chaos: FAILED (workers): lost or duplicated parts" >&2
    exit 1
  fi
fi
fi
echo "chaos: 0 lost, 0 duplicated"
