#!/usr/bin/env bash
# Checks by the field's own tools, from the registry (pinned), against the release binary:
#
#   cargo build --release && bash tests/tools/run.sh
#
# 1. Schemathesis: every check of the served OpenAPI document (responses and SSE events
#    match their schemas, every status documented, schema-valid input accepted and
#    invalid input refused), fixed seed, 25 examples an operation (schemathesis.toml says
#    the one relaxation and why).
# 2. PedPy reads a run's trajectory export and measures it as the run does
#    (pedpy_check.py).
#
# The tools go into a venv under target/python-tools. Without python3 the checks are
# skipped with a message; SHIPEVAC_REQUIRE_TOOLS=1 (CI) makes that a failure. Ends with
# "N passed, M failed" and exits non-zero on any failure.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BIN="${SHIPEVAC_BIN:-$ROOT/target/release/shipevac}"
VENV="$ROOT/target/python-tools"
PINS=(schemathesis==4.32.5 pedpy==1.5.1)

skip() {
  echo "tools: SKIPPED: $1" >&2
  if [ "${SHIPEVAC_REQUIRE_TOOLS:-0}" = 1 ]; then echo "0 passed, 1 failed"; exit 1; fi
  echo "0 passed, 0 failed (skipped)"
  exit 0
}

[ -x "$BIN" ] || { echo "tools: $BIN not found; run 'cargo build --release' first" >&2; echo "0 passed, 1 failed"; exit 1; }
command -v python3 >/dev/null || skip "python3 not found (install python3 and python3-venv)"

if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c 'import schemathesis, pedpy' 2>/dev/null; then
  echo "tools: installing ${PINS[*]} into $VENV"
  if ! python3 -m venv "$VENV" 2>/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
      python3 -m venv "$VENV"
    else
      skip "python3 -m venv failed (install python3-venv)"
    fi
  fi
  "$VENV/bin/pip" install -q --disable-pip-version-check "${PINS[@]}"
fi

# shellcheck source=../lib/server.sh
source "$ROOT/tests/lib/server.sh"
TMP="$(mktemp -d)"
cleanup() {
  stop_server
  rm -rf "$TMP"
}
trap cleanup EXIT
PASSED=0
FAILED=0

# 1. The contract, against a fresh service.
if ! start_server "$BIN" "$TMP/contract.db" "$TMP/server.log"; then
  echo "tools: the server did not answer in 60 s" >&2
  cat "$TMP/server.log" >&2
  echo "0 passed, 1 failed"
  exit 1
fi
URL="$SERVER_URL"
echo "tools: Schemathesis against $URL"
# Every check but use_after_free: the API's only DELETEs (a job, a sweep) cancel, and the
# job stays readable with its final state `cancelled` (docs/service.md), so "a deleted
# resource is gone" applies to none of them. On the command line, because `--checks all`
# there outranks the config file's per-operation switches.
if (cd "$TMP" && "$VENV/bin/schemathesis" --config-file "$HERE/schemathesis.toml" run \
      "$URL/api/v1/openapi.json" --checks all --exclude-checks use_after_free \
      --seed 1 --max-examples 25 --workers 1 \
      --generation-database none --no-color); then
  PASSED=$((PASSED + 1))
else
  FAILED=$((FAILED + 1))
fi
stop_server

# 2. PedPy: IMO test 4's room with everyone starting 1.5 m or more before the door, one
# run, frames every 0.1 s.
"$VENV/bin/python" - "$ROOT/examples/verification/imo-04.json" "$TMP/room.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["population"]["groups"][0]["placement"]["region"]["polygon"] = [[0, 0], [6.5, 0], [6.5, 5], [0, 5]]
d["time_limit_s"] = 300
json.dump(d, open(sys.argv[2], "w"))
PY
echo "tools: PedPy on a run's trajectories"
if "$BIN" run "$TMP/room.json" --report "$TMP/report.json" --trajectories "$TMP/traj.txt" \
      --frame-dt 0.1 >/dev/null \
   && "$VENV/bin/python" "$HERE/pedpy_check.py" "$TMP/traj.txt" "$TMP/report.json" "$TMP/room.json"; then
  PASSED=$((PASSED + 1))
else
  FAILED=$((FAILED + 1))
fi

echo "$PASSED passed, $FAILED failed"
[ "$FAILED" = 0 ]
