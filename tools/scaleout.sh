#!/usr/bin/env bash
# The scale-out figure: one 40-point sweep (1 sea state × 5 speeds × 8 headings around the
# seed scenario, examples/costa-allegra-500.json with PEOPLE passengers and REPS runs per
# option) on the API alone plus N `shipevac worker --threads 1` processes sharing one
# PostgreSQL, for each N in WORKERS. Prints the wall time from submission to the stored
# result, and how many parts each worker did.
#
#   cargo build --release && bash tools/with-postgres.sh bash tools/scaleout.sh
#
# Knobs (environment): WORKERS ("1 2"), PEOPLE (100), REPS (3).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${SHIPEVAC_BIN:-$ROOT/target/release/shipevac}"
WORKERS="${WORKERS:-1 2}"
PEOPLE="${PEOPLE:-100}"
REPS="${REPS:-3}"
: "${SHIPEVAC_TEST_PG:?run under tools/with-postgres.sh (or set SHIPEVAC_TEST_PG)}"
PSQL="$(ls /usr/lib/postgresql/*/bin/psql 2>/dev/null | head -n1)"; PSQL="${PSQL:-psql}"
TMP="$(mktemp -d)"
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$TMP"
}
trap cleanup EXIT

python3 - "$ROOT/examples/costa-allegra-500.json" "$PEOPLE" "$REPS" >"$TMP/sweep.json" <<'EOF'
import json, sys
sc = json.load(open(sys.argv[1]))
sc["population"]["count"], sc["replications"] = int(sys.argv[2]), int(sys.argv[3])
print(json.dumps({"name": "scale-out", "scenario": sc, "sea_points": [6],
                  "speeds_kn": [0, 5, 10, 15, 20],
                  "headings_deg": [0, 30, 60, 90, 120, 150, 180, 210]}))
EOF

for n in $WORKERS; do
  db="scaleout_${n}_$RANDOM"
  "$PSQL" "$SHIPEVAC_TEST_PG" -qc "CREATE DATABASE $db"
  pg="${SHIPEVAC_TEST_PG%/*}/$db"
  q() { "$PSQL" "$pg" -tAc "$1"; }
  PIDS=()
  "$BIN" serve --addr 127.0.0.1:0 --workers 0 --db "$pg" >"$TMP/api.out" 2>"$TMP/api.log" &
  PIDS+=($!)
  for _ in $(seq 1 200); do grep -q '^shipevac: listening on ' "$TMP/api.out" && break; sleep 0.05; done
  base="$(sed -n 's/^shipevac: listening on //p' "$TMP/api.out")"
  for i in $(seq 1 "$n"); do
    "$BIN" worker --db "$pg" --threads 1 --name "w$i" --poll-secs 0.2 >"$TMP/w$i.out" 2>"$TMP/w$i.log" &
    PIDS+=($!)
  done
  for i in $(seq 1 "$n"); do
    for _ in $(seq 1 200); do grep -q 'ready' "$TMP/w$i.out" && break; sleep 0.05; done
  done
  t0=$(date +%s.%N)
  curl -s -o /dev/null -X POST "$base/api/v1/sweeps" -H 'content-type: application/json' \
    --data-binary @"$TMP/sweep.json"
  until [ "$(q "SELECT COUNT(*) FROM jobs WHERE parent_id IS NULL AND status IN ('done','failed','cancelled')")" = 1 ]; do
    sleep 0.2
  done
  t1=$(date +%s.%N)
  parts="$(q "SELECT COUNT(*) FROM jobs WHERE parent_id IS NOT NULL AND status = 'done'")"
  per="$(q "SELECT string_agg(worker || ' ' || n, ', ' ORDER BY worker) FROM (SELECT a.worker, COUNT(*) n FROM job_attempts a JOIN jobs j ON j.id = a.job_id WHERE j.parent_id IS NOT NULL AND a.outcome = 'done' GROUP BY a.worker) w")"
  status="$(q "SELECT status FROM jobs WHERE parent_id IS NULL")"
  printf '%s worker(s): %.1f s wall, sweep %s, %s parts (%s runs of %s people); parts per worker: %s\n' \
    "$n" "$(echo "$t1 - $t0" | bc -l)" "$status" "$parts" "$((40 * REPS))" "$PEOPLE" "$per"
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  PIDS=()
done
