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
  # The chaos run (issue 26): Redis with Sentinel and a replica, three
  # replicas, HAProxy and robots in Run and unary mode while replicas,
  # Redis' master, HAProxy and links fail at random for 60 s (seed fixed);
  # then every episode is checked against its undisturbed run and every
  # session's step read back (scripts/chaos.py). About three minutes here:
  # 60 s of faults, the undisturbed runs after, the set-up.
  add_test(NAME cluster.chaos
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/chaos.py
                   --duration=60 --seed=1
                   --rbplan-sim $<TARGET_FILE:rbplan-sim>
                   --server-binary $<TARGET_FILE:rbplan-server>
                   --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  set_tests_properties(cluster.chaos PROPERTIES TIMEOUT 900 LABELS cluster RUN_SERIAL TRUE)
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

# The chaos run's history checker flags a doubled and a lost step, a session
# a step ahead or behind, a belief that differs (no processes).
add_test(NAME cluster.chaos_check
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/chaos_check_test.py)
set_tests_properties(cluster.chaos_check PROPERTIES LABELS cluster)
