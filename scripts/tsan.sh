#!/usr/bin/env bash
# ThreadSanitizer run of the session, scheduling and store code
# (docs/ARCHITECTURE.md, Invariants): builds the server's unit tests and the
# store tests in build-tsan with -DRBPLAN_TSAN=ON and runs them, among them 8
# sessions updating and planning in parallel on real agents, racing writers
# on one SQLite file and on one Redis (a redis-server of the test's own), and
# the faults injected into the store.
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
# folder:target
tests=(
  server:rbplan_server_session_concurrency_test
  server:rbplan_server_session_manager_test
  server:rbplan_server_fair_queue_test
  server:rbplan_server_session_store_test
  server:rbplan_server_worker_pool_test
  store:rbplan_store_durable_session_store_test
  store:rbplan_store_fault_injection_test
  store:rbplan_store_redis_session_backend_test
  store:rbplan_store_redis_production_test
  store:rbplan_store_store_reachability_test
)
targets=()
for entry in "${tests[@]}"; do targets+=("${entry#*:}"); done
cmake --build "$build_dir" -j "${RBPLAN_JOBS:-$(nproc)}" --target "${targets[@]}"
# halt_on_error: the first race fails the run; second_deadlock_stack helps
# read lock-order reports.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
for entry in "${tests[@]}"; do
  echo "tsan: ${entry#*:}"
  "$build_dir/tests/${entry%%:*}/${entry#*:}" "$@"
done
echo "tsan: all passed"
