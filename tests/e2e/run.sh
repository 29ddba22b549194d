#!/usr/bin/env bash
# Real-browser tests of the dashboard: Playwright (playwright-core) driving Debian's
# chromium headless against the release binary.
#
#   cargo build --release && bash tests/e2e/run.sh
#
# Installs chromium (apt) if missing, runs `npm ci` here, starts
# `target/release/shipevac serve` on a free port with a temporary database, runs the
# tests, stops the server. Screenshots: target/e2e/*.png. Ends with "N passed, M failed"
# and exits non-zero on any failure.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BIN="${SHIPEVAC_BIN:-$ROOT/target/release/shipevac}"
OUT="$ROOT/target/e2e"
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
mkdir -p "$OUT"

if [ ! -x "$BIN" ]; then
  echo "e2e: $BIN not found; run 'cargo build --release' first" >&2
  echo "0 passed, 1 failed"
  exit 1
fi

if [ ! -x "$CHROMIUM" ]; then
  echo "e2e: installing chromium (apt)"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi

# The report tests read the printed PDFs with poppler's pdftotext and pdfinfo.
if ! command -v pdftotext >/dev/null || ! command -v pdfinfo >/dev/null; then
  echo "e2e: installing poppler-utils (apt)"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq poppler-utils >/dev/null
fi

(cd "$HERE" && npm ci --no-audit --no-fund --loglevel=error)

TMP="$(mktemp -d)"
SERVER_PID=""
cleanup() {
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in $(seq 1 50); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$SERVER_PID" 2>/dev/null || true
  fi
  rm -rf "$TMP"
}
trap cleanup EXIT

# A free port: let the kernel choose one.
PORT="$(node -e 'const s=require("net").createServer();s.listen(0,"127.0.0.1",()=>{console.log(s.address().port);s.close()})')"
"$BIN" serve --addr "127.0.0.1:$PORT" --db "$TMP/e2e.db" >"$OUT/server.log" 2>&1 &
SERVER_PID=$!

for _ in $(seq 1 100); do
  if curl -fsS "http://127.0.0.1:$PORT/api/v1/health" >/dev/null 2>&1; then break; fi
  if ! kill -0 "$SERVER_PID" 2>/dev/null; then
    echo "e2e: the server did not start; see $OUT/server.log" >&2
    cat "$OUT/server.log" >&2
    echo "0 passed, 1 failed"
    exit 1
  fi
  sleep 0.1
done

set +e
(cd "$HERE" && BASE_URL="http://127.0.0.1:$PORT" SHOT_DIR="$OUT" CHROMIUM="$CHROMIUM" \
  node --test --test-concurrency=1 --test-reporter=spec --test-reporter-destination=stdout \
       --test-reporter=tap --test-reporter-destination="$OUT/results.tap" \
       dashboard.test.mjs)
STATUS=$?
set -e

PASSED="$(grep -c '^ok ' "$OUT/results.tap" || true)"
FAILED="$(grep -c '^not ok ' "$OUT/results.tap" || true)"
if [ "$STATUS" -ne 0 ] && [ "$FAILED" -eq 0 ]; then FAILED=1; fi
echo "screenshots: $OUT/*.png; server log: $OUT/server.log"
echo "$PASSED passed, $FAILED failed"
[ "$STATUS" -eq 0 ] && [ "$FAILED" -eq 0 ]
