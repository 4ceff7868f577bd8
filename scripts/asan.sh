#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of the server: builds
# rbplan-server, its unit tests, the store tests and the integration tests in
# build-asan with -DRBPLAN_SANITIZE=ON, then runs them, and the cluster test
# (three sanitized replicas on one Redis behind HAProxy, killed and
# restarted, and cut from Redis and HAProxy in network namespaces:
# tests/cluster); the integration and cluster tests start the
# sanitized server as a child process, so a leak, overflow or UB in the
# server fails them (the server exits non-zero, or its stderr shows the report).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${RBPLAN_ASAN_BUILD_DIR:-build-asan}"
bash scripts/install-deps.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRBPLAN_SANITIZE=ON \
  -DRBPLAN_BUILD_BENCHMARKS=OFF >/dev/null
unit_tests=(
  rbplan_server_fair_queue_test
  rbplan_server_config_conversion_test
  rbplan_server_plan_budget_test
  rbplan_server_session_concurrency_test
  rbplan_server_session_manager_test
  rbplan_server_session_store_test
  rbplan_server_worker_pool_test
)
store_tests=(
  rbplan_store_durable_session_store_test
  rbplan_store_fault_injection_test
  rbplan_store_redis_session_backend_test
  rbplan_store_redis_production_test
  rbplan_store_session_snapshot_codec_test
  rbplan_store_store_reachability_test
)
integration_tests=(
  rbplan_integration_session_lifecycle_test
  rbplan_integration_run_stream_test
  rbplan_integration_deadline_overload_test
  rbplan_integration_operations_test
)
cmake --build "$build_dir" -j "${RBPLAN_JOBS:-$(nproc)}" \
  --target rbplan-server rbplan-sim rbplan_python_stubs "${unit_tests[@]}" "${store_tests[@]}" \
  "${integration_tests[@]}"
# The server's own exit code carries a sanitizer failure into the shutdown
# test; detect_leaks covers what is still allocated at exit.
export ASAN_OPTIONS="detect_leaks=1 abort_on_error=0 exitcode=23 ${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1 ${UBSAN_OPTIONS:-}"
for test in "${unit_tests[@]}"; do
  echo "asan: $test"
  "$build_dir/tests/server/$test" "$@"
done
for test in "${store_tests[@]}"; do
  echo "asan: $test"
  "$build_dir/tests/store/$test" "$@"
done
for test in "${integration_tests[@]}"; do
  echo "asan: $test"
  "$build_dir/tests/integration/$test" "$@"
done
echo "asan: cluster.failover, cluster.partitions"
# partitions needs root for its namespaces (skipped, exit 77, without).
ctest --test-dir "$build_dir" -R '^cluster\.(failover|partitions)$' --output-on-failure
echo "asan: all passed"
