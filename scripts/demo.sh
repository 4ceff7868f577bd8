#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts rbplan-server with its
# embedded defaults (sessions in memory) on a free loopback port, plays one
# rbplan-sim episode of the canonical scenario against it, prints the
# summary and stops the server. Arguments go to rbplan-sim, e.g.
#   bash scripts/demo.sh --iterations=200 --planner=pomcpow --filter=sirpf
# RBPLAN_BUILD_DIR picks the build folder (default build/); RBPLAN_SKIP_BUILD=1
# reuses it as it is (no install, no build), to rerun the demo quickly.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${RBPLAN_BUILD_DIR:-build}"
if [[ "${RBPLAN_SKIP_BUILD:-0}" != 1 ]]; then
  bash scripts/build.sh >/dev/null
fi

server_out="$(mktemp)"
server_pid=""
stop_server() {
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid" 2>/dev/null || true
    # Graceful shutdown is quick with nothing in flight; bounded anyway.
    for _ in $(seq 1 100); do
      kill -0 "$server_pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -KILL "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  rm -f "$server_out"
}
trap stop_server EXIT
trap 'exit 130' INT TERM

# Port 0: the OS picks a free port, and the server's "listening on" line says
# which.
# Metrics off so that the demo never collides with a fixed metrics port.
"$build_dir/server/rbplan-server" --host 127.0.0.1 --port 0 --metrics-port=-1 \
  >"$server_out" 2>&1 </dev/null &
server_pid=$!

address=""
for _ in $(seq 1 300); do  # at most 30 s
  # The server may say other things first (its stderr is here too: the open
  # files limit it raised), so the line is looked for, not taken first.
  listening_line="$(grep -m 1 -E '^listening on ' "$server_out" 2>/dev/null || true)"
  if [[ "$listening_line" =~ listening\ on\ ([^[:space:]]+:[0-9]+) ]]; then
    address="${BASH_REMATCH[1]}"
    break
  fi
  if ! kill -0 "$server_pid" 2>/dev/null; then
    echo "demo: rbplan-server exited before listening:" >&2
    cat "$server_out" >&2
    exit 1
  fi
  sleep 0.1
done
if [[ -z "$address" ]]; then
  echo "demo: rbplan-server did not say 'listening on' within 30 s" >&2
  exit 1
fi
echo "demo: rbplan-server listening on $address (pid $server_pid)"

# One episode is at most 50 plans; 300 s bounds even a slow machine.
timeout 300 "$build_dir/sim/rbplan-sim" --server="$address" --episodes=1 --print_steps "$@"
