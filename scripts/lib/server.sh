# Sourced by scripts that need a gearrattle-server for the length of their run.
#
#   start_gearrattle_server NAME BINARY LOG [SERVER ARGS...]
#     starts BINARY with its output in LOG, waits up to 30 s for its "listening on
#     HOST:PORT" line, and sets server_pid and server_address; exits 3 (the CLI's code for
#     a server error) with the log on stderr when the server dies or stays silent. NAME
#     prefixes the messages. A trap on EXIT stops the server (SIGTERM: it drains, then exits).

server_pid=""
server_address=""

stop_gearrattle_server() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
}

start_gearrattle_server() {
  local name=$1 binary=$2 log=$3
  shift 3
  "$binary" "$@" >"$log" 2>&1 &
  server_pid=$!
  trap stop_gearrattle_server EXIT
  for _ in $(seq 1 300); do
    server_address=$(sed -n 's/.*listening on \([^ ]*:[0-9]*\).*/\1/p' "$log" | head -n 1)
    [ -n "$server_address" ] && return 0
    if ! kill -0 "$server_pid" 2>/dev/null; then
      echo "$name: gearrattle-server exited; its log:" >&2
      cat "$log" >&2
      exit 3
    fi
    sleep 0.1
  done
  echo "$name: gearrattle-server did not report 'listening' within 30 s" >&2
  exit 3
}
