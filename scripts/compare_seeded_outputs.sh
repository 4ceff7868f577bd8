#!/usr/bin/env bash
# Checks that a refactor left behaviour bit for bit unchanged: runs the same
# seeded, iteration-capped workloads with two sets of built programs and
# compares every output file byte for byte, after masking the fields that
# legitimately differ between two runs of the very same binaries (wall-clock
# times, latencies, the random session ids, the OS-picked port).
#
#   scripts/compare_seeded_outputs.sh OLD_BIN_DIR NEW_BIN_DIR [WORK_DIR]
#
# Each BIN_DIR holds rbplan-server, rbplan-sim, rbplan-experiments and
# rbplan-episode. Outputs go to WORK_DIR/old and WORK_DIR/new (WORK_DIR
# defaults to a fresh mktemp directory, kept for inspection): outputs/ is what
# is compared, logs/ has every command line, stderr and the experiments' and
# server's console output (not compared: it mixes timings into its lines; the
# CSVs carry the same numbers).
# Exit 0: every file identical, one line per file. Exit 1: the first differing
# file and line are named (a program that fails on the NEW side only shows up
# as a difference in outputs/exit_status.txt and in its missing files).
# Exit 2: usage error, or the OLD programs could not run the workload.
#
# What runs, per side (the programs of that side only; seeds are the same on
# both sides):
#  * rbplan-experiments, the experiments behind docs/results/*.csv:
#    - full grids, 6 episodes: table1, ess, nees, reward_vs_iterations,
#      speedup_eq, presets (every map of the family). All are iteration-capped,
#      so everything but their timing columns is deterministic.
#    - --quick grids, 4 episodes: reward_vs_iterations, reward_vs_time, speedup,
#      equal_time, root_q (root_q's full grid is 200 starts x 6 actions of
#      500-iteration episodes: too slow here). reward_vs_time and equal_time are
#      driven by time budgets (the iterations a plan gets depend on the
#      machine's speed), so only their structure is compared (labels, budgets,
#      caps, episode counts, upper bounds), every outcome column is masked;
#      speedup interpolates over measured ms, so only its reference rows and
#      returns are compared.
#  * rbplan-server on 127.0.0.1, port 0 (the OS picks a free one; the script
#    reads it from the server's "listening on" line, waits at most 30 s, and
#    stops the server on exit, TERM then KILL after 10 s), and rbplan-sim
#    against it: 4 episodes each, --iterations=100 (no time budget: the cap
#    alone bounds each plan, so plans are repeatable), --steps_csv,
#    --episodes_csv and stdout:
#      canonical map:        rbpf + rb-pomcpow (run mode, --print_steps),
#                            sirpf + pomcpow (run mode)
#      two-obstacles map:    rbpf + rb-pomcpow, sirpf + pomcpow (unary mode,
#                            --concurrency=2)
#      sparse-landmarks map: rbpf + pomcpow-rb-sampled (run mode, concurrency 2)
#      also:                 canonical rbpf + rb-pomcp (run mode), two-obstacles
#                            sirpf + pomcp with --planner-preset=paper (unary)
#      canonical, 1 episode: the --html viewer page with search trees
#                            (unary mode, --tree_depth=2 --tree_steps=1,2)
#    (rbplan-sim has no map-family flag; the maps are world/maps/map_family.cc's
#    two-obstacles and sparse-landmarks written as --config_json scenarios.)
#  * rbplan-episode (in process, --iterations caps every plan, no budget):
#    rbpf + rb-pomcpow with the --html viewer and trees, sirpf + pomcpow, and
#    rbpf + rb-pomcpow with --quadrature=gh:3; stdout and the page.
#
# What is masked (scripts/compare_seeded_outputs.py has the exact rules; found
# by reading sim/sim_csv.cc, sim/sim_report.cc, sim/episode_main.cc,
# sim/experiments/*.cc and client/viewer/viewer_document.cc, and checked by
# running the same binaries twice):
#  * experiments: median_ms, mean_ms, us_per_particle (table1), mean_plan_ms,
#    reference_ms, *_ms_to_match, how, speedup / time ratios; the outcome
#    columns of the time-budgeted reward_vs_time and equal_time_maps.
#  * rbplan-sim CSVs: plan_ms, call_ms (steps); mean_plan_ms, wall_s, session
#    (episodes; the session id is 128 random bits per episode).
#  * stdout: the plan_ms column of step lines, mean_plan_ms=, "in X s",
#    "plan time X ms", the 127.0.0.1:<port> address.
#  * viewer pages: "plan_ms", "call_ms", sim session ids, the address.
#
# Self-test: RBPLAN_COMPARE_SEED_OFFSET=N adds N to every seed of the NEW side
# only, which must make the comparison fail (exit 1). Runtime on this 2-core
# machine: about 40 s in all when idle, about 100 s with both cores busy.
set -euo pipefail

usage() {
  echo "usage: $0 OLD_BIN_DIR NEW_BIN_DIR [WORK_DIR]" >&2
  exit 2
}
[[ $# -ge 2 && $# -le 3 ]] || usage

script_dir="$(cd "$(dirname "$0")" && pwd)"
python=/usr/bin/python3
programs=(rbplan-server rbplan-sim rbplan-experiments rbplan-episode)
seed_offset="${RBPLAN_COMPARE_SEED_OFFSET:-0}"
[[ "$seed_offset" =~ ^[0-9]+$ ]] || { echo "compare: RBPLAN_COMPARE_SEED_OFFSET must be a non-negative integer" >&2; exit 2; }

abs_dir() { (cd "$1" && pwd); }
old_bin="$(abs_dir "$1")" || usage
new_bin="$(abs_dir "$2")" || usage
for bin in "$old_bin" "$new_bin"; do
  for p in "${programs[@]}"; do
    if [[ ! -x "$bin/$p" ]]; then
      echo "compare: $bin/$p is missing or not executable" >&2
      exit 2
    fi
  done
done
if [[ $# -eq 3 ]]; then
  mkdir -p "$3"
  work="$(abs_dir "$3")"
else
  work="$(mktemp -d "${TMPDIR:-/tmp}/rbplan-compare.XXXXXX")"
fi
# Only directories this script made are ever wiped.
for side in old new; do
  if [[ -e "$work/$side" ]]; then
    if [[ ! -f "$work/$side/.rbplan-compare" ]]; then
      echo "compare: $work/$side exists and was not made by this script; not touching it" >&2
      exit 2
    fi
    rm -rf "${work:?}/$side"
  fi
done

export LC_ALL=C TZ=UTC
# Bounds on every program run (seconds) and on the server's start.
run_timeout=600
server_start_timeout=30

log() { echo "compare: $*" >&2; }

server_pid=""
stop_server() {
  if [[ -n "$server_pid" ]]; then
    if kill -0 "$server_pid" 2>/dev/null; then
      kill -TERM "$server_pid" 2>/dev/null || true
      for _ in $(seq 1 100); do  # at most 10 s
        kill -0 "$server_pid" 2>/dev/null || break
        sleep 0.1
      done
      kill -KILL "$server_pid" 2>/dev/null || true
    fi
    wait "$server_pid" 2>/dev/null || true
    server_pid=""
  fi
}
trap stop_server EXIT
trap 'exit 130' INT TERM

# start_server BIN LOG: sets server_address.
server_address=""
start_server() {
  local bin="$1" out="$2"
  "$bin/rbplan-server" --host 127.0.0.1 --port 0 --metrics-port=-1 >"$out" 2>&1 </dev/null &
  server_pid=$!
  server_address=""
  local tries=$((server_start_timeout * 10))
  for _ in $(seq 1 "$tries"); do
    if [[ "$(head -n 5 "$out" 2>/dev/null || true)" =~ listening\ on\ ([^[:space:]]+:[0-9]+) ]]; then
      server_address="${BASH_REMATCH[1]}"
      return 0
    fi
    kill -0 "$server_pid" 2>/dev/null || break
    sleep 0.1
  done
  log "rbplan-server ($bin) did not say 'listening on' within ${server_start_timeout} s:"
  cat "$out" >&2
  stop_server
  return 1
}

# Map scenarios of world/maps/map_family.cc as SessionConfig JSON.
write_maps() {
  local dir="$1"
  cat >"$dir/two-obstacles.json" <<'EOF'
{"localization": {"obstacles": [{"center": {"x": -6.5, "y": -6.0}, "radius": 1.5},
                                {"center": {"x": -2.5, "y": -3.5}, "radius": 1.2}]}}
EOF
  cat >"$dir/sparse-landmarks.json" <<'EOF'
{"localization": {"landmarks": [{"x": -15.0, "y": 5.0}, {"x": 10.0, "y": -15.0},
                                {"x": 10.0, "y": 10.0}]}}
EOF
}

# run SIDE NAME STDOUT_FILE -- COMMAND...: runs COMMAND (bounded), records its
# exit status in outputs/exit_status.txt and its command line in logs/.
run() {
  local side="$1" name="$2" stdout_file="$3"
  shift 4
  local dir="$work/$side"
  printf '%s:' "$name" >>"$dir/logs/commands.txt"
  printf ' %q' "$@" >>"$dir/logs/commands.txt"
  printf '\n' >>"$dir/logs/commands.txt"
  local rc=0
  timeout "$run_timeout" "$@" >"$stdout_file" 2>"$dir/logs/$name.stderr" </dev/null || rc=$?
  echo "$name $rc" >>"$dir/outputs/exit_status.txt"
  if [[ $rc -ne 0 ]]; then
    log "$side: $name exited with $rc (stderr: $dir/logs/$name.stderr)"
    tail -n 5 "$dir/logs/$name.stderr" >&2 || true
    if [[ "$side" == old ]]; then
      log "the OLD programs cannot run this workload; nothing to compare"
      exit 2
    fi
  fi
  return 0
}

# run_side SIDE BIN_DIR SEED_OFFSET
run_side() {
  local side="$1" bin="$2" offset="$3"
  local dir="$work/$side" out="$work/$side/outputs"
  mkdir -p "$dir/logs" "$dir/inputs" "$out/experiments-full" "$out/experiments-quick" \
    "$out/sim" "$out/episode"
  touch "$dir/.rbplan-compare"
  : >"$out/exit_status.txt"
  write_maps "$dir/inputs"
  local seed=$((1 + offset))
  local start=$SECONDS
  cd "$dir"  # anything a program writes to its working directory stays here

  # -- rbplan-experiments ----------------------------------------------------
  run "$side" experiments-full "$dir/logs/experiments-full.stdout" -- \
    "$bin/rbplan-experiments" --out="$out/experiments-full" --threads=2 --episodes=6 \
    --seed="$seed" --only=table1,ess,nees,reward_vs_iterations,speedup_eq,presets
  run "$side" experiments-quick "$dir/logs/experiments-quick.stdout" -- \
    "$bin/rbplan-experiments" --out="$out/experiments-quick" --threads=2 --quick --episodes=4 \
    --seed="$seed" --only=reward_vs_iterations,reward_vs_time,speedup,equal_time,root_q
  log "$side: experiments done ($((SECONDS - start)) s)"

  # -- rbplan-server + rbplan-sim --------------------------------------------
  start_server "$bin" "$dir/logs/server.log" || exit 2
  log "$side: rbplan-server listening on $server_address"
  local common=(--server="$server_address" --episodes=4 --seed="$seed" --iterations=100
                --progress=false)
  sim() {  # sim NAME FLAGS...
    local name="$1"
    shift
    run "$side" "sim-$name" "$out/sim/$name.stdout" -- "$bin/rbplan-sim" "${common[@]}" \
      --steps_csv="$out/sim/$name.steps.csv" --episodes_csv="$out/sim/$name.episodes.csv" "$@"
  }
  sim canonical-rbpf-rb-pomcpow --mode=run --filter=rbpf --planner=rb-pomcpow --print_steps
  sim canonical-sirpf-pomcpow --mode=run --filter=sirpf --planner=pomcpow
  sim two-obstacles-rbpf-rb-pomcpow --mode=unary --concurrency=2 \
    --config_json="$dir/inputs/two-obstacles.json" --filter=rbpf --planner=rb-pomcpow
  sim two-obstacles-sirpf-pomcpow --mode=unary --concurrency=2 \
    --config_json="$dir/inputs/two-obstacles.json" --filter=sirpf --planner=pomcpow
  sim sparse-landmarks-rbpf-pomcpow-rb-sampled --mode=run --concurrency=2 \
    --config_json="$dir/inputs/sparse-landmarks.json" --filter=rbpf --planner=pomcpow-rb-sampled
  sim canonical-rbpf-rb-pomcp --mode=run --filter=rbpf --planner=rb-pomcp
  sim two-obstacles-sirpf-pomcp-paper --mode=unary --config_json="$dir/inputs/two-obstacles.json" \
    --filter=sirpf --planner=pomcp --planner-preset=paper
  sim viewer-rbpf-rb-pomcpow --mode=unary --episodes=1 --filter=rbpf --planner=rb-pomcpow \
    --html="$out/sim/viewer-rbpf-rb-pomcpow.html" --html_particles=50 --tree_depth=2 \
    --tree_steps=1,2
  stop_server
  log "$side: simulator done ($((SECONDS - start)) s)"

  # -- rbplan-episode ----------------------------------------------------------
  run "$side" episode-rbpf-rb-pomcpow "$out/episode/rbpf-rb-pomcpow.stdout" -- \
    "$bin/rbplan-episode" --seed="$seed" --filter=rbpf --planner=rb-pomcpow --iterations=100 \
    --html="$out/episode/rbpf-rb-pomcpow.html" --html_particles=50 --tree_depth=2
  run "$side" episode-sirpf-pomcpow "$out/episode/sirpf-pomcpow.stdout" -- \
    "$bin/rbplan-episode" --seed="$((seed + 1))" --filter=sirpf --planner=pomcpow \
    --iterations=200
  run "$side" episode-rbpf-rb-pomcpow-gh3 "$out/episode/rbpf-rb-pomcpow-gh3.stdout" -- \
    "$bin/rbplan-episode" --seed="$((seed + 2))" --filter=rbpf --planner=rb-pomcpow \
    --iterations=50 --quadrature=gh:3
  log "$side: done in $((SECONDS - start)) s"
}

total_start=$SECONDS
log "OLD=$old_bin NEW=$new_bin WORK=$work (NEW seed offset $seed_offset)"
run_side old "$old_bin" 0
run_side new "$new_bin" "$seed_offset"
cd "$work"
rc=0
"$python" "$script_dir/compare_seeded_outputs.py" "$work/old" "$work/new" || rc=$?
log "compared in $((SECONDS - total_start)) s total; outputs kept in $work"
exit "$rc"
