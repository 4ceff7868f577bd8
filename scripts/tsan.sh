#!/usr/bin/env bash
# ThreadSanitizer run of the session and scheduling code (docs/ARCHITECTURE.md,
# Invariants): builds
# the server's unit tests in build-tsan with -DRBPLAN_TSAN=ON and runs them,
# among them 8 sessions updating and planning in parallel on real agents.
#
# Debian's abseil and gRPC are not built with TSan, so the server's
# synchronization uses std::mutex (pthread, which TSan intercepts) and these
# tests stay off the network. Extra arguments go to the test binaries
# (e.g. --gtest_repeat=5).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${RBPLAN_TSAN_BUILD_DIR:-build-tsan}"
bash scripts/install-deps.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRBPLAN_TSAN=ON \
  -DRBPLAN_BUILD_BENCHMARKS=OFF >/dev/null
tests=(
  rbplan_server_session_concurrency_test
  rbplan_server_session_manager_test
  rbplan_server_fair_queue_test
  rbplan_server_session_store_test
  rbplan_server_worker_pool_test
)
cmake --build "$build_dir" -j "${RBPLAN_JOBS:-$(nproc)}" --target "${tests[@]}"
# halt_on_error: the first race fails the run; second_deadlock_stack helps
# read lock-order reports.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
for test in "${tests[@]}"; do
  echo "tsan: $test"
  "$build_dir/tests/server/$test" "$@"
done
echo "tsan: all passed"
