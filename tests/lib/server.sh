# A release server for the test scripts (tests/e2e/run.sh, tests/tools/run.sh), sourced:
# started on a port the kernel picks (the server prints its URL), waited for until its
# health answers, and stopped.
#
#   start_server BIN DB LOG   sets SERVER_PID and SERVER_URL; fails if the server dies
#                             or does not answer within 60 s
#   stop_server               TERM, up to 10 s, then KILL

SERVER_PID=""
SERVER_URL=""

start_server() {
  local bin="$1" db="$2" log="$3" url
  "$bin" serve --addr 127.0.0.1:0 --db "$db" >"$log" 2>&1 &
  SERVER_PID=$!
  for _ in $(seq 1 600); do
    url="$(grep -oE 'http://127\.0\.0\.1:[0-9]+' "$log" | head -1 || true)"
    if [ -n "$url" ] && curl -fsS "$url/api/v1/health" >/dev/null 2>&1; then
      SERVER_URL="$url"
      return 0
    fi
    kill -0 "$SERVER_PID" 2>/dev/null || return 1
    sleep 0.1
  done
  return 1
}

stop_server() {
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in $(seq 1 100); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$SERVER_PID" 2>/dev/null || true
  fi
  SERVER_PID=""
}
