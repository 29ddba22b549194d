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

# shellcheck source=../lib/server.sh
source "$ROOT/tests/lib/server.sh"
TMP="$(mktemp -d)"
cleanup() {
  stop_server
  rm -rf "$TMP"
}
trap cleanup EXIT

if ! start_server "$BIN" "$TMP/e2e.db" "$OUT/server.log"; then
  echo "e2e: the server did not start; see $OUT/server.log" >&2
  cat "$OUT/server.log" >&2
  echo "0 passed, 1 failed"
  exit 1
fi

set +e
(cd "$HERE" && BASE_URL="$SERVER_URL" SHOT_DIR="$OUT" CHROMIUM="$CHROMIUM" \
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
