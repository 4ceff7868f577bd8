#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ (clang, ASan + UBSan) for MINUTES each.
#
#   bash scripts/fuzz.sh MINUTES [TARGET ...]     (default: every target)
#
# Builds build-fuzz (-DRBPLAN_FUZZ=ON, clang), then runs each target on a
# working corpus seeded from fuzz/corpus/<target> (new inputs stay in
# build-fuzz/corpus/<target>; merge the interesting ones back with
# `<target> -merge=1 fuzz/corpus/<target> build-fuzz/corpus/<target>`).
# A crash input is written to fuzz/crashes/<target>/ (commit it, minimized
# with -minimize_crash=1: ctest's corpus replay then runs it forever after)
# and the script exits 1. Prints each target's executions per second and
# coverage from libFuzzer's final statistics. Not run by CI (ctest replays
# the corpus instead, fuzz.replay.*).
set -euo pipefail

minutes=${1:?usage: scripts/fuzz.sh MINUTES [TARGET ...]}
shift
root=$(cd "$(dirname "$0")/.." && pwd)
build=${RBPLAN_FUZZ_BUILD_DIR:-$root/build-fuzz}
targets=("$@")
if ((${#targets[@]} == 0)); then targets=(request_fuzzer snapshot_fuzzer text_fuzzer); fi

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is needed (apt-get install clang)" >&2; exit 2; }
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DRBPLAN_FUZZ=ON \
  -DRBPLAN_BUILD_TESTS=OFF -DRBPLAN_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target "${targets[@]}" -j "${RBPLAN_JOBS:-2}"

failed=0
for target in "${targets[@]}"; do
  corpus=$build/corpus/$target
  crashes=$root/fuzz/crashes/$target
  mkdir -p "$corpus" "$crashes"
  log=$build/$target.log
  echo "== $target: $minutes minute(s)"
  set +e
  "$build/fuzz/$target" "$corpus" "$root/fuzz/corpus/$target" \
    -max_total_time=$((minutes * 60)) -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$crashes/" >"$log" 2>&1
  code=$?
  set -e
  grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|^stat::new_units_added" "$log" || true
  grep -E "^#[0-9]+.*DONE" "$log" | tail -1 || true
  if ((code != 0)); then
    echo "$target: FAILED (exit $code); see $log and $crashes" >&2
    failed=1
  fi
done
exit $failed
