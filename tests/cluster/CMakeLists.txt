# Several replicas on one Redis behind HAProxy (scripts/cluster.py), driven by
# rbplan-sim and the Python client: failover, Redis restarts and racing
# replicas (issue 13). The script starts and stops every process itself.
if(TARGET rbplan_python_stubs)
  add_test(NAME cluster.failover
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.py
                   --rbplan-sim $<TARGET_FILE:rbplan-sim>
                   --server-binary $<TARGET_FILE:rbplan-server>
                   --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  # Timeouts with room for scripts/asan.sh's sanitized servers (about 3x
  # slower: failover took 562 s there, 2026-12-24).
  set_tests_properties(cluster.failover PROPERTIES TIMEOUT 1200 LABELS cluster)
  # Partitions (issue 26): network namespaces and nftables cuts made by the
  # test (root), slow links through tests/support/fault_proxy.py. Skipped
  # (exit 77) where namespaces cannot be made.
  add_test(NAME cluster.partitions
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/partition_test.py
                   --rbplan-sim $<TARGET_FILE:rbplan-sim>
                   --server-binary $<TARGET_FILE:rbplan-server>
                   --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  set_tests_properties(cluster.partitions PROPERTIES TIMEOUT 600 LABELS cluster
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
else()
  add_test(NAME cluster.failover_needs_python_stubs COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(cluster.failover_needs_python_stubs PROPERTIES LABELS cluster)
endif()

# HAProxy's gRPC health check in docker/haproxy/rbplan.cfg is the bytes
# scripts/haproxy_grpc_check.py makes (and explains).
add_test(NAME cluster.haproxy_check_bytes
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/haproxy_grpc_check.py
                 --check ${PROJECT_SOURCE_DIR}/docker/haproxy/rbplan.cfg)
set_tests_properties(cluster.haproxy_check_bytes PROPERTIES LABELS cluster)
