#!/bin/bash
# The measurements of docs/PERFORMANCE.md, "Service under load": plans at 1x,
# 2x and 10x the server's capacity (closed and open loop), the gRPC overhead
# of one plan, CreateSession latency and the server's memory with 10,000
# RBPF-100 sessions. Loopback only; every run is bounded in calls or time.
#
#   client/load/service_under_load.sh [BUILD_DIR] [OUT_DIR] [SECONDS]
#
# Writes one JSON report per run into OUT_DIR and prints a summary table.
# The load generator shares the cores with the server, and on a shared
# machine other builds would share them too: each run goes through
# quiet_run.py, which starts it only when no other process has used CPU for
# 2 s and runs it again if one did meanwhile; the "foreign" column is the
# load (in cores) other processes put on the machine during the kept run.
set -euo pipefail

build=${1:-build-load}
out=${2:-/tmp/rbplan-service-under-load}
seconds=${3:-10}
load=$build/client/load/rbplan-load
overhead=$build/client/load/rbplan-plan-overhead
server_binary=$build/server/rbplan-server
quiet="$(dirname "$0")/quiet_run.py"
mkdir -p "$out"

# quiet NAME COMMAND...: COMMAND under quiet_run.py, its note in NAME.quiet.
quiet() {
  local name=$1
  shift
  /usr/bin/python3 "$quiet" --wait=240 --attempts=5 --exclude-pid="$server_pid" --note="$out/$name.quiet" -- "$@"
}

server_pid=""
stop_server() {
  if [[ -n "$server_pid" ]]; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
    server_pid=""
  fi
}
trap stop_server EXIT

# Starts rbplan-server on a free loopback port with the given extra flags and
# sets $address and $server_pid.
start_server() {
  local fifo="$out/server.stdout"
  "$server_binary" --host 127.0.0.1 --port 0 --metrics-port=-1 "$@" >"$fifo" 2>"$out/server.stderr" &
  server_pid=$!
  for _ in $(seq 100); do
    address=$(sed -n 's/^listening on //p' "$fifo")
    [[ -n "$address" ]] && return 0
    sleep 0.1
  done
  echo "server did not start" >&2
  exit 1
}

echo "load before: $(uptime)"
start_server --max-sessions=10000

# Capacity = workers x 1 s / budget = 2 x 1 s / 20 ms = 100 plans/s.
# Plans are given an iteration cap they never reach, so each uses its budget.
common=(--server="$address" --mode=plan --budget=20ms --iterations=1000000
        --duration="${seconds}s" --warmup=2s --format=json --max-time=5m)
for concurrency in 2 4 20; do
  quiet closed_c$concurrency "$load" "${common[@]}" --concurrency=$concurrency \
      --output="$out/closed_c$concurrency.json"
  # More sessions than threads: a call never follows its own session's
  # previous call straight away.
  quiet closed_c${concurrency}_s$((4 * concurrency)) "$load" "${common[@]}" \
      --concurrency=$concurrency --sessions=$((4 * concurrency)) \
      --output="$out/closed_c${concurrency}_s$((4 * concurrency)).json"
done
for rate in 100 200 1000; do
  quiet open_r$rate "$load" "${common[@]}" --concurrency=20 --sessions=80 --rate=$rate \
      --output="$out/open_r$rate.json"
done

quiet overhead "$overhead" --server="$address" --calls=1000 --warmup=100 --iterations=50 \
    >"$out/overhead.txt"
cat "$out/overhead.txt"
stop_server

# Memory: a fresh server, 10,000 default sessions (RBPF, 100 particles), a
# few plans, VmRSS before, after creating them and after the plans.
start_server --max-sessions=10000
quiet memory_10000 "$load" --server="$address" --mode=plan --sessions=10000 --concurrency=2 --calls=200 \
    --iterations=50 --budget=20ms --server-pid="$server_pid" --format=json --max-time=10m \
    --output="$out/memory_10000.json"
stop_server
echo "load after: $(uptime)"

/usr/bin/python3 - "$out" <<'PY'
import glob, json, os, sys
out = sys.argv[1]
def foreign(name):
    try:
        note = open(os.path.join(out, name + ".quiet")).read()
        return note.split()[0].split("=")[1]
    except (OSError, IndexError):
        return "?"
print(f"{'run':<16}{'calls/s':>9}{'ok/s':>8}{'p50':>8}{'p99':>8}{'max':>8}{'refused':>9}"
      f"{'ref p50':>9}{'ref p99':>9}{'other':>7}{'srch p50':>9}{'srch p99':>9}{'ovh p50':>8}"
      f"{'foreign':>8}")
for path in sorted(glob.glob(os.path.join(out, "*.json"))):
    r = json.load(open(path))
    name = os.path.basename(path)[:-5]
    lat, ref, srv = r["latency_ms"], r["refused_latency_ms"], r["server"]
    print(f"{name:<16}{r['requests_per_sec']:>9.1f}{r['accepted_per_sec']:>8.1f}"
          f"{lat['p50']:>8.2f}{lat['p99']:>8.2f}{lat['slowest']:>8.2f}{r['refused']:>9}"
          f"{ref['p50']:>9.3f}{ref['p99']:>9.3f}{r['failed']:>7}"
          f"{srv['search_ms']['p50']:>9.2f}{srv['search_ms']['p99']:>9.2f}"
          f"{srv['overhead_ms']['p50']:>8.3f}{foreign(name):>8}")
print(f"overhead run: foreign {foreign('overhead')}")
m = json.load(open(os.path.join(out, "memory_10000.json")))
create = m["setup"]["rpcs"]["CreateSession"]["latency_ms"]
mem = m["memory"]
print(f"CreateSession (10,000): p50 {create['p50']:.3f} ms, p99 {create['p99']:.3f} ms, "
      f"max {create['slowest']:.3f} ms")
print(f"VmRSS: before {mem['vmrss_kib_before']/1024:.1f} MiB, after 10,000 sessions "
      f"{mem['vmrss_kib_after_setup']/1024:.1f} MiB, after plans {mem['vmrss_kib_after_run']/1024:.1f} MiB, "
      f"{mem['per_session_kib']:.1f} KiB per session")
PY
