#!/bin/bash
# The measurements of docs/PERFORMANCE.md, "Service under load": plans at 1x,
# 2x and 10x the server's capacity (closed and open loop), the gRPC overhead
# of one plan, CreateSession latency and the server's memory with 10,000
# RBPF-100 sessions. Loopback only; every run is bounded in calls or time.
#
#   client/load/service_under_load.sh [BUILD_DIR] [OUT_DIR] [SECONDS]
#
# Writes one JSON report per run into OUT_DIR and prints a summary table.
# Before each load run, tools/budget_floor.cc measures the machine's own
# share of a plan's tail at that moment (a perfect anytime planner on two
# threads: its p99 and its share of plans over budget + 2 ms), because this
# virtual machine's stalls come and go from minute to minute.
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
floor=$build/tools/rbplan_budget_floor
server_binary=$build/server/rbplan-server
quiet="$(dirname "$0")/quiet_run.py"
mkdir -p "$out"

# quiet NAME COMMAND...: COMMAND under quiet_run.py, its note in NAME.quiet.
quiet() {
  local name=$1
  shift
  /usr/bin/python3 "$quiet" --wait=240 --attempts=5 --exclude-pid="$server_pid" --note="$out/$name.quiet" -- "$@"
}

# floor NAME: the perfect planner's 20 ms plans (2 threads x 150), in NAME.floor.
floor() {
  "$floor" --budget=20ms --plans=150 --threads=2 >"$out/$1.floor"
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
common=(--server="$address" --server-pid="$server_pid" --mode=plan --budget=20ms --iterations=1000000
        --duration="${seconds}s" --warmup=2s --format=json --max-time=5m)
for concurrency in 2 4 20; do
  floor closed_c$concurrency
  quiet closed_c$concurrency "$load" "${common[@]}" --concurrency=$concurrency \
      --output="$out/closed_c$concurrency.json"
  # More sessions than threads: a call never follows its own session's
  # previous call straight away.
  floor closed_c${concurrency}_s$((4 * concurrency))
  quiet closed_c${concurrency}_s$((4 * concurrency)) "$load" "${common[@]}" \
      --concurrency=$concurrency --sessions=$((4 * concurrency)) \
      --output="$out/closed_c${concurrency}_s$((4 * concurrency)).json"
done
for rate in 100 200 1000; do
  floor open_r$rate
  quiet open_r$rate "$load" "${common[@]}" --concurrency=20 --sessions=80 --rate=$rate \
      --output="$out/open_r$rate.json"
done

# Clients that need the answer within budget + 2 ms say so with their
# deadline: budget + 7 ms, which the server's 5 ms --deadline-margin turns into
# "end the search by budget + 2 ms after arrival" (docs/API.md, the budget
# rule). A plan that queued then searches for what is left.
for concurrency in 2 4 20; do
  name=tight_c${concurrency}_s$((4 * concurrency))
  floor $name
  quiet $name "$load" "${common[@]}" --deadline-margin=7ms --concurrency=$concurrency \
      --sessions=$((4 * concurrency)) --output="$out/$name.json"
done
for rate in 100 200 1000; do
  floor tight_open_r$rate
  quiet tight_open_r$rate "$load" "${common[@]}" --deadline-margin=7ms --concurrency=20 \
      --sessions=80 --rate=$rate --output="$out/tight_open_r$rate.json"
done

# The overhead five times: its p50 moves by ~0.1 ms from run to run with the
# machine's state, so the median of the runs is the figure.
for run in 1 2 3 4 5; do
  quiet overhead_$run "$overhead" --server="$address" --calls=1000 --warmup=100 --iterations=50 \
      >"$out/overhead_$run.txt"
done
cat "$out/overhead_1.txt"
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
def floor(name):
    try:
        text = open(os.path.join(out, name + ".floor")).read()
        p99 = float(text.split("p99")[1].split()[0])
        share = text.split("over budget + 2 ms:")[1].split("(")[1].split(")")[0]
        return f"{p99:.2f}/{share}"
    except (OSError, IndexError, ValueError):
        return "?"
print(f"{'run':<16}{'calls/s':>9}{'ok/s':>8}{'p50':>8}{'p99':>8}{'max':>8}{'refused':>9}"
      f"{'ref p50':>9}{'ref p99':>9}{'other':>7}{'srch p50':>9}{'srch p99':>9}{'ovh p50':>8}"
      f"{'foreign':>8}{'floor p99/over':>16}{'RSS MiB':>9}")
for path in sorted(glob.glob(os.path.join(out, "*.json"))):
    r = json.load(open(path))
    name = os.path.basename(path)[:-5]
    lat, ref, srv = r["latency_ms"], r["refused_latency_ms"], r["server"]
    print(f"{name:<16}{r['requests_per_sec']:>9.1f}{r['accepted_per_sec']:>8.1f}"
          f"{lat['p50']:>8.2f}{lat['p99']:>8.2f}{lat['slowest']:>8.2f}{r['refused']:>9}"
          f"{ref['p50']:>9.3f}{ref['p99']:>9.3f}{r['failed']:>7}"
          f"{srv['search_ms']['p50']:>9.2f}{srv['search_ms']['p99']:>9.2f}"
          f"{srv['overhead_ms']['p50']:>8.3f}{foreign(name):>8}{floor(name):>16}"
          f"{((r.get('memory') or {}).get('vmrss_kib_after_run') or 0) / 1024:>9.1f}")
overheads = []
for run in range(1, 6):
    try:
        text = open(os.path.join(out, f"overhead_{run}.txt")).read()
    except OSError:
        continue
    line = lambda key: next(l for l in text.splitlines() if key in l)
    total = float(line("overhead (p50").split(":")[1].split()[0])
    minus = float(line("latency - search").split("p50")[1].split()[0])
    health = float(line("Health.Check").split("p50")[1].split()[0])
    overheads.append(total)
    print(f"overhead run {run}: p50 gRPC - p50 in process {total:.3f} ms, gRPC latency - search "
          f"p50 {minus:.3f} ms, Health.Check p50 {health:.3f} ms, foreign {foreign(f'overhead_{run}')}")
if overheads:
    print(f"overhead, median of {len(overheads)} runs: {sorted(overheads)[len(overheads) // 2]:.3f} ms")
m = json.load(open(os.path.join(out, "memory_10000.json")))
create = m["setup"]["rpcs"]["CreateSession"]["latency_ms"]
mem = m["memory"]
print(f"CreateSession (10,000): p50 {create['p50']:.3f} ms, p99 {create['p99']:.3f} ms, "
      f"max {create['slowest']:.3f} ms")
print(f"VmRSS: before {mem['vmrss_kib_before']/1024:.1f} MiB, after 10,000 sessions "
      f"{mem['vmrss_kib_after_setup']/1024:.1f} MiB, after plans {mem['vmrss_kib_after_run']/1024:.1f} MiB, "
      f"{mem['per_session_kib']:.1f} KiB per session")
PY
