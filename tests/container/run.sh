#!/usr/bin/env bash
# Container test: builds the image, runs rbplan-server in it on a free
# loopback port, waits (bounded) for its health check to say SERVING, drives
# it with the clients the image carries, checks the answers, stops it with
# SIGTERM and prints a timing summary. See docs/CONTAINER.md.
#
#   bash tests/container/run.sh
#
# Environment:
#   ENGINE=podman          container engine (podman is what this machine has;
#                          docker should work but is untested here)
#   IMAGE=localhost/rbplan:container-test
#   SKIP_BUILD=1           use IMAGE as it is (no build)
#   HEALTH_TIMEOUT=60      seconds to wait for SERVING
#   STRICT=1               a skipped check (rbplan-sim / rbplan-load not built
#                          yet) fails the run instead of being reported
#
# Host needs: the engine, bash, python3 (JSON), curl (metrics). Everything
# listens on 127.0.0.1 only (--network=host, RBPLAN_HOST=127.0.0.1).
set -euo pipefail
cd "$(dirname "$0")/../.."

engine=${ENGINE:-podman}
image=${IMAGE:-localhost/rbplan:container-test}
health_timeout=${HEALTH_TIMEOUT:-60}
name=rbplan-container-test-$$
limits_name=$name-limits
for tool in "$engine" python3 curl; do
  command -v "$tool" >/dev/null || { echo "container test: needs $tool" >&2; exit 1; }
done

now_ms() { date +%s%3N; }
t_start=$(now_ms)
declare -a timing_names=() timing_ms=()
phase_start=0
begin() { phase_start=$(now_ms); echo "== $1"; }
end() { timing_names+=("$1"); timing_ms+=($(($(now_ms) - phase_start))); }

failures=0
skipped=()
pass() { echo "  ok   $*"; }
fail() { echo "  FAIL $*"; failures=$((failures + 1)); }
skip() { echo "  SKIP $*"; skipped+=("$*"); }
# check DESCRIPTION COMMAND...: runs COMMAND, pass/fail by its status.
check() {
  local what=$1
  shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}

cleanup() {
  local status=$?
  for container in "$name" "$limits_name"; do
    if "$engine" inspect "$container" >/dev/null 2>&1; then
      if ((status != 0 || failures != 0)); then
        echo "-- logs of $container (last 40 lines)"
        "$engine" logs "$container" 2>&1 | tail -40 || true
      fi
      "$engine" stop -t 5 "$container" >/dev/null 2>&1 || true
      "$engine" rm -f "$container" >/dev/null 2>&1 || true
    fi
  done
}
trap cleanup EXIT
trap 'echo "container test: command failed at line $LINENO" >&2' ERR

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# Run the image's CLI inside a running container (the image's own binaries).
cli() { "$engine" exec "$1" rbplan --server="127.0.0.1:$2" --deadline=10s --output=json "${@:3}"; }
json() { python3 -c "import json, sys; d = json.load(sys.stdin); print($1)"; }
has_program() { "$engine" exec "$1" sh -c "command -v $2" >/dev/null 2>&1; }

# run_detached NAME ARGS...: starts a container. Its stderr goes to a file:
# podman without systemd complains there that it cannot schedule the periodic
# health checks (this script runs them itself); shown only on failure.
run_detached() {
  local container=$1
  shift
  "$engine" run -d --name "$container" --network=host "$@" >/dev/null 2>"/tmp/$container.run.log" ||
    { cat "/tmp/$container.run.log" >&2; return 1; }
  rm -f "/tmp/$container.run.log"
}

# Polls the image's HEALTHCHECK command until it passes; bounded.
wait_healthy() {
  local container=$1 deadline=$(($(date +%s) + health_timeout))
  while (($(date +%s) < deadline)); do
    if [ "$("$engine" inspect -f '{{.State.Running}}' "$container" 2>/dev/null)" != true ]; then
      echo "  container $container is not running" >&2
      return 1
    fi
    if "$engine" exec "$container" rbplan-healthcheck >/dev/null 2>&1; then return 0; fi
    sleep 0.2
  done
  echo "  no SERVING within ${health_timeout}s" >&2
  return 1
}

# --- build ------------------------------------------------------------------
begin "build $image"
if [ "${SKIP_BUILD:-0}" = 1 ]; then
  "$engine" image inspect "$image" >/dev/null 2>&1 ||
    { echo "SKIP_BUILD=1 but no image $image" >&2; exit 1; }
  echo "  SKIP_BUILD=1: using the existing image"
else
  build_flags=(--network=host)
  if [ "$engine" = podman ]; then build_flags+=(--format docker --pull=never); fi
  "$engine" build "${build_flags[@]}" -f docker/Dockerfile -t "$image" . >/tmp/"$name".build.log 2>&1 ||
    { tail -40 /tmp/"$name".build.log; echo "image build failed (log: /tmp/$name.build.log)" >&2; exit 1; }
  rm -f /tmp/"$name".build.log
fi
end build
image_size=$("$engine" image inspect -f '{{.Size}}' "$image")
echo "  image size: $((image_size / 1000000)) MB"
check "HEALTHCHECK kept in the image" \
  test "$("$engine" image inspect -f '{{json .Config.Healthcheck}}' "$image" 2>/dev/null || true)" != null
check "runs as a non-root user" test "$("$engine" image inspect -f '{{.Config.User}}' "$image")" = 10001:10001

# --- start ------------------------------------------------------------------
port=$(free_port)
metrics_port=$(free_port)
begin "start on 127.0.0.1:$port (metrics $metrics_port), configured by environment"
run_detached "$name" -e RBPLAN_HOST=127.0.0.1 -e RBPLAN_PORT="$port" \
  -e RBPLAN_METRICS_PORT="$metrics_port" "$image"
check "health SERVING within ${health_timeout}s" wait_healthy "$name"
end "start to SERVING"
first_line=$("$engine" logs "$name" 2>/dev/null | sed -n 1p)
check "first stdout line is 'listening on 127.0.0.1:$port' (got '$first_line')" \
  test "$first_line" = "listening on 127.0.0.1:$port"
if [ "$engine" = podman ]; then
  check "podman healthcheck run (the image's HEALTHCHECK)" \
    sh -c "$engine healthcheck run $name >/dev/null"
fi

# --- rbplan CLI: a short control loop -----------------------------------------
begin "rbplan CLI: create, plan, update, get, delete"
session=$(cli "$name" "$port" create --seed=7 --iterations=200)
session_name=$(json 'd["name"]' <<<"$session")
check "create returns sessions/{id} (got $session_name)" test "${session_name#sessions/}" != "$session_name"
# The true world, noise free, from the canonical start (-10, -10, pi/4):
# a state the server's initial belief covers. The observation is range and
# bearing (relative to heading, wrapped) to the four landmarks
# (docs/ARCHITECTURE.md, The canonical scenario).
truth="-10 -10 0.7853981633974483"
observe() {
  python3 - "$@" <<'PY'
import math, sys
x, y, th = map(float, sys.argv[1:4])
out = []
for lx, ly in [(-10, 0), (0, -10), (5, 5), (-5, 5)]:
    b = math.atan2(ly - y, lx - x) - th
    b = math.atan2(math.sin(b), math.cos(b))
    out += [math.hypot(lx - x, ly - y), b]
print(",".join(repr(v) for v in out))
PY
}
step_world() {  # x y th v omega -> x' y' th' (dt = 1, mean noise)
  python3 -c 'import math, sys; x, y, th, v, w = map(float, sys.argv[1:6]);
print(x + v * math.cos(th), y + v * math.sin(th), th + w)' "$@"
}
loop_ok=1
for step in 0 1 2; do
  plan=$(cli "$name" "$port" plan "$session_name" --iterations=200) || { loop_ok=0; break; }
  action=$(json 'd["action"]' <<<"$plan")
  read -r v w < <(json '" ".join(str(p) for p in d["actionParameters"])' <<<"$plan")
  iterations=$(json 'int(d["statistics"]["iterations"])' <<<"$plan")
  if ! [[ "$action" =~ ^[0-5]$ ]] || ((iterations <= 0 || iterations > 200)); then
    echo "  step $step: bad plan: action $action, $iterations iterations"
    loop_ok=0
    break
  fi
  # shellcheck disable=SC2086
  truth=$(step_world $truth "$v" "$w")
  # shellcheck disable=SC2086
  update=$(cli "$name" "$port" update "$session_name" --action="$action" \
    --observation="$(observe $truth)" --expected_step="$step") || { loop_ok=0; break; }
  got_step=$(json 'int(d["step"])' <<<"$update")
  ess=$(json 'd["normalizedEss"]' <<<"$update")
  if ! python3 -c "import sys; sys.exit(not (0 < $ess <= 1))" || ((got_step != step + 1)); then
    echo "  step $step: bad update: step $got_step, ESS $ess"
    loop_ok=0
    break
  fi
  echo "  step $step: action $action (v=$v, w=$w), $iterations iterations, ESS $ess"
done
check "3 plan + update steps" test "$loop_ok" = 1
got=$(cli "$name" "$port" get "$session_name")
check "get: step 3" test "$(json 'int(d["step"])' <<<"$got")" = 3
# shellcheck disable=SC2086
check "belief mean within 2 m of the true position" python3 -c '
import json, math, sys
d = json.loads(sys.argv[1]); x, y = map(float, sys.argv[2:4])
m = d["belief"]["mean"]
sys.exit(not math.hypot(m[0] - x, m[1] - y) < 2.0)' "$got" $truth
# A retried (stale) step: rejected or answered idempotently, never applied.
repeated_step_not_applied() {
  # shellcheck disable=SC2086
  cli "$name" "$port" update "$session_name" --action=0 --observation="$(observe $truth)" \
    --expected_step=0 >/dev/null 2>&1 || true
  [ "$(cli "$name" "$port" get "$session_name" | json 'int(d["step"])')" = 3 ]
}
check "a stale expected_step is not applied" repeated_step_not_applied
error=$("$engine" exec "$name" rbplan --server="127.0.0.1:$port" update "$session_name" \
  --action=0 --observation=1,2,3 2>&1 >/dev/null || true)
check "wrong observation length: INVALID_ARGUMENT (got '$error')" \
  test "${error#rbplan: INVALID_ARGUMENT}" != "$error"
check "delete" sh -c "$engine exec $name rbplan --server=127.0.0.1:$port delete $session_name >/dev/null"
error=$("$engine" exec "$name" rbplan --server="127.0.0.1:$port" get "$session_name" 2>&1 >/dev/null || true)
check "get after delete: NOT_FOUND" test "${error#rbplan: NOT_FOUND}" != "$error"
end "CLI"

# --- rbplan-sim ---------------------------------------------------------------
# Whole episodes of the true world (sim/) against the server, over a Run
# stream and over unary calls: every episode must end (goal, obstacle or the
# step limit) within 50 steps, with finite returns, and the CSV must hold a
# row per episode. With seeds and an iteration cap (the budget far above what
# 50 iterations need) plans are deterministic, so both modes must play the
# very same episodes.
begin "rbplan-sim"
sim_checks() {  # MODE EPISODES
  local csv=/tmp/rbplan-sim-$1.csv out
  out=$("$engine" exec "$name" rbplan-sim --server="127.0.0.1:$port" --mode="$1" \
    --episodes="$2" --concurrency=2 --iterations=50 --budget_ms=5000 --seed=11 --progress=false \
    --episodes_csv="$csv") || { echo "  rbplan-sim --mode=$1 exited with $?"; return 1; }
  printf '%s\n' "$out" | tail -n 4 | sed 's/^/  | /'
  "$engine" exec "$name" cat "$csv" | python3 -c '
import csv, math, sys
rows = list(csv.DictReader(sys.stdin)); want = int(sys.argv[1]); bad = []
for r in rows:
    steps = int(r["steps"])
    if r["outcome"] not in ("goal", "obstacle", "step-limit"): bad.append("outcome " + r["outcome"])
    if not 1 <= steps <= 50: bad.append("steps %d" % steps)
    if (r["outcome"] == "step-limit") != (steps == 50): bad.append("step-limit at %d" % steps)
    if not all(math.isfinite(float(r[k])) for k in ("return", "discounted_return")):
        bad.append("return " + r["return"])
if len(rows) != want: bad.append("%d episodes, wanted %d" % (len(rows), want))
print("  %s: %s" % (sys.argv[2], ", ".join("%s in %s steps" % (r["outcome"], r["steps"]) for r in rows)))
with open(sys.argv[3], "w") as f:
    for r in rows: f.write("%s %s %s %s\n" % (r["episode"], r["outcome"], r["steps"], r["return"]))
if bad: print("  bad: " + "; ".join(bad)); sys.exit(1)' "$2" "$1" "/tmp/$name.sim-$1.txt"
}
if has_program "$name" rbplan-sim; then
  check "rbplan-sim --mode=run: 2 episodes end properly" sim_checks run 2
  check "rbplan-sim --mode=unary: 2 episodes end properly" sim_checks unary 2
  check "run and unary modes play the same episodes" \
    cmp -s "/tmp/$name.sim-run.txt" "/tmp/$name.sim-unary.txt"
  rm -f "/tmp/$name.sim-run.txt" "/tmp/$name.sim-unary.txt"
else
  skip "rbplan-sim: not in the image (no target in this tree)"
fi
end "rbplan-sim"

# --- rbplan-load --------------------------------------------------------------
# Short closed-loop runs at concurrency 2 (the cores) in each mode: every
# call must succeed; the latencies are reported, not judged (the machine is
# shared, and our p99 target, docs/ARCHITECTURE.md, Performance targets, is a
# benchmark, not a test). So the calls'
# deadlines are generous (budget + 10 s): on this virtual machine the host
# stalls a vCPU for up to tens of milliseconds now and then, which the default
# budget + 10 ms deadline would turn into a DEADLINE_EXCEEDED now and then.
begin "rbplan-load"
load_checks() {  # MODE CALLS
  local report
  report=$("$engine" exec "$name" rbplan-load --server="127.0.0.1:$port" --mode="$1" \
    --concurrency=2 --calls="$2" --budget=20ms --deadline-margin=10s --format=json \
    --max_time=60s) || {
    echo "  rbplan-load --mode=$1 exited with $?"
    return 1
  }
  python3 -c '
import json, sys
d = json.loads(sys.argv[1]); calls = int(sys.argv[2]); l = d["latency_ms"]
print("  %s: %d calls, %d ok, %d refused, %d failed; %.0f/s; p50 %.2f ms, p99 %.2f ms"
      % (sys.argv[3], d["count"], d["ok"], d["refused"], d["failed"], d["requests_per_sec"],
         l["p50"], l["p99"]))
if d["failed"] or d["refused"] or d["ok"] != calls or d["status_codes"] != {"OK": calls}:
    print("  errors: %s" % json.dumps(d.get("error_examples")))
    sys.exit(1)' "$report" "$2" "$1"
}
if has_program "$name" rbplan-load; then
  check "rbplan-load --mode=plan: 200 calls, all OK" load_checks plan 200
  check "rbplan-load --mode=step: 100 calls, all OK" load_checks step 100
  check "rbplan-load --mode=run: 100 calls, all OK" load_checks run 100
else
  skip "rbplan-load: not in the image (no target in this tree)"
fi
end "rbplan-load"

# --- metrics ------------------------------------------------------------------
begin "metrics on 127.0.0.1:$metrics_port"
metrics=$(curl -fsS --max-time 5 "http://127.0.0.1:$metrics_port/metrics" || true)
check "/metrics has rbplan_plan_latency_seconds" grep -q '^rbplan_plan_latency_seconds_count' <<<"$metrics"
check "/metrics counted the plans" python3 -c '
import re, sys
m = re.search(r"^rbplan_plan_latency_seconds_count(\{[^}]*\})? ([0-9.e+]+)", sys.argv[1], re.M)
sys.exit(not (m and float(m.group(2)) >= 3))' "$metrics"
end "metrics"

# --- graceful stop ------------------------------------------------------------
begin "stop (SIGTERM)"
"$engine" stop -t 40 "$name" >/dev/null 2>&1
exit_code=$("$engine" inspect -f '{{.State.ExitCode}}' "$name")
check "exit code 0 after SIGTERM (got $exit_code)" test "$exit_code" = 0
end "stop"

# --- flags on the command line, limits from the environment ---------------------
# A second, short run: the port comes as a flag (so the health check must find
# it through the entrypoint's address file) and RBPLAN_MAX_SESSIONS=1 must
# reach the server as --max_sessions=1.
limits_port=$(free_port)
begin "flags: --port=$limits_port on the command line, RBPLAN_MAX_SESSIONS=1"
run_detached "$limits_name" -e RBPLAN_HOST=127.0.0.1 -e RBPLAN_METRICS_PORT=-1 \
  -e RBPLAN_MAX_SESSIONS=1 "$image" --port="$limits_port"
check "health SERVING on the flag's port" wait_healthy "$limits_name"
check "first session created" sh -c "$engine exec $limits_name rbplan --server=127.0.0.1:$limits_port \
  create >/dev/null"
error=$("$engine" exec "$limits_name" rbplan --server="127.0.0.1:$limits_port" create 2>&1 >/dev/null || true)
check "second session: RESOURCE_EXHAUSTED (got '$error')" \
  test "${error#rbplan: RESOURCE_EXHAUSTED}" != "$error"
"$engine" stop -t 40 "$limits_name" >/dev/null 2>&1
end "flags run"

# --- summary ------------------------------------------------------------------
total=$(($(now_ms) - t_start))
echo
echo "timing (s):"
for i in "${!timing_names[@]}"; do
  awk -v n="${timing_names[$i]}" -v ms="${timing_ms[$i]}" 'BEGIN { printf "  %-18s %7.1f\n", n, ms / 1000 }'
done
awk -v ms="$total" 'BEGIN { printf "  %-18s %7.1f\n", "total", ms / 1000 }'
echo "image: $image, $((image_size / 1000000)) MB"
if ((${#skipped[@]})); then
  echo "skipped: ${#skipped[@]} (hooks for rbplan-sim / rbplan-load, see this script)"
fi
if ((failures)); then
  echo "container test: $failures check(s) FAILED"
  exit 1
fi
if ((${#skipped[@]})) && [ "${STRICT:-0}" = 1 ]; then
  echo "container test: STRICT=1 and ${#skipped[@]} check(s) skipped"
  exit 1
fi
echo "container test: all checks passed"
