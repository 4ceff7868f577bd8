# The durable session stores against their real engines: the snapshot codec,
# SQLite files made by the tests, and a redis-server each test starts on a
# loopback port of its own (tests/support/redis_process.h).
include(GoogleTest)

set(RBPLAN_STORE_TESTS
    session_snapshot_codec_test
    durable_session_store_test
    redis_session_backend_test
    redis_production_test
    cluster_limits_test
    fault_injection_test
    store_reachability_test)
foreach(test_name ${RBPLAN_STORE_TESTS})
  add_executable(rbplan_store_${test_name} ${test_name}.cc)
  target_link_libraries(rbplan_store_${test_name} PRIVATE rbplan_server_lib rbplan_test_redis_process
                        rbplan_test_fault_injecting_backend GTest::gtest GTest::gmock
                        GTest::gtest_main)
  rbplan_set_warnings(rbplan_store_${test_name})
  gtest_discover_tests(rbplan_store_${test_name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS "store")
endforeach()
