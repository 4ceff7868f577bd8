# Integration tests over loopback gRPC: each starts the real rbplan-server as
# a child process on 127.0.0.1 with ports picked by the system.
include(GoogleTest)

add_library(rbplan_integration_support STATIC http_get.cc raw_http2.cc)
target_include_directories(rbplan_integration_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_integration_support PUBLIC rbplan_test_server_process rbplan_proto
                      rbplan_core gRPC::grpc++ absl::status absl::statusor absl::strings
                      absl::time GTest::gtest)
rbplan_set_warnings(rbplan_integration_support)

set(RBPLAN_INTEGRATION_TESTS
    auth_test
    belief_contract_test
    budget_rule_test
    connection_hygiene_test
    deadline_overload_test
    exposure_test
    fair_share_test
    operations_test
    plugin_service_test
    request_decoding_test
    run_stream_test
    search_rescue_service_test
    session_lifecycle_test
    shutdown_test
    stream_timeouts_test
    tls_test)
foreach(test_name ${RBPLAN_INTEGRATION_TESTS})
  add_executable(rbplan_integration_${test_name} ${test_name}.cc)
  target_link_libraries(rbplan_integration_${test_name} PRIVATE rbplan_integration_support
                        rbplan_reflection_proto GTest::gtest GTest::gtest_main)
  add_dependencies(rbplan_integration_${test_name} rbplan-server)
  if(test_name STREQUAL "operations_test")
    target_link_libraries(rbplan_integration_${test_name} PRIVATE rbplan_test_redis_process)
  endif()
  rbplan_set_warnings(rbplan_integration_${test_name})
  # Each test spawns servers: run them one binary at a time per label so the
  # overload test is not starved by its neighbours.
  gtest_discover_tests(rbplan_integration_${test_name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS "integration" RUN_SERIAL TRUE)
endforeach()

# The container's health check script, run with the build's rbplan CLI.
target_compile_definitions(
  rbplan_integration_connection_hygiene_test
  PRIVATE RBPLAN_HEALTHCHECK_SCRIPT="${PROJECT_SOURCE_DIR}/docker/healthcheck.sh"
          RBPLAN_CLI_BINARY="$<TARGET_FILE:rbplan>")
add_dependencies(rbplan_integration_connection_hygiene_test rbplan)
# TLS: the client library's credentials from PEM files, and the container's
# health check script speaking TLS with the build's CLI.
target_link_libraries(rbplan_integration_tls_test PRIVATE rbplan_client)
target_compile_definitions(
  rbplan_integration_tls_test
  PRIVATE RBPLAN_HEALTHCHECK_SCRIPT="${PROJECT_SOURCE_DIR}/docker/healthcheck.sh"
          RBPLAN_CLI_BINARY="$<TARGET_FILE:rbplan>")
add_dependencies(rbplan_integration_tls_test rbplan)
# Tokens: their SHA-256 (OpenSSL, as the server's token file keeps them) and
# TLS client certificates.
target_link_libraries(rbplan_integration_auth_test PRIVATE rbplan_client OpenSSL::Crypto)
target_link_libraries(rbplan_integration_exposure_test PRIVATE OpenSSL::Crypto)
# Model plug-ins over the wire: the example light-dark plug-in, loaded by
# the server from a directory the test makes.
target_compile_definitions(rbplan_integration_plugin_service_test PRIVATE
  RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>")
add_dependencies(rbplan_integration_plugin_service_test rbplan_example_light_dark)
