# Several replicas on one Redis behind HAProxy (scripts/cluster.py), driven by
# rbplan-sim and the Python client: failover, Redis restarts and racing
# replicas (issue 13). The script starts and stops every process itself.
if(TARGET rbplan_python_stubs)
  add_test(NAME cluster.failover
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.py
                   --rbplan-sim $<TARGET_FILE:rbplan-sim>
                   --server-binary $<TARGET_FILE:rbplan-server>
                   --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  set_tests_properties(cluster.failover PROPERTIES TIMEOUT 600 LABELS cluster)
else()
  add_test(NAME cluster.failover_needs_python_stubs COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(cluster.failover_needs_python_stubs PROPERTIES LABELS cluster)
endif()
