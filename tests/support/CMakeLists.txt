# The beacon model: a test-only second model plugged in through the model
# seam of the core, the wire and the world layers (tests/server's
# model_seam_test), touching none of the localization model's files.
add_library(rbplan_test_beacon_model STATIC beacon_model/beacon_scenario.cc)
target_include_directories(rbplan_test_beacon_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_test_beacon_model PUBLIC rbplan_core rbplan_wire rbplan_world)
rbplan_set_warnings(rbplan_test_beacon_model)

# The compiled-in twin of the example light-dark plug-in (header-only):
# tests/plugins' light_dark_twin_test and bench/plugin_model.
add_library(rbplan_test_light_dark_model INTERFACE)
target_include_directories(rbplan_test_light_dark_model INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_test_light_dark_model INTERFACE rbplan_core)

# A redis-server of a test's own (tests/store): needs no rbplan-server, so
# it is defined before the return() below. hiredis for its PING and
# commands; PkgConfig::HIREDIS of server/ is local to that directory.
if(NOT TARGET PkgConfig::HIREDIS)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
endif()
add_library(rbplan_test_redis_process STATIC redis_process.cc)
target_include_directories(rbplan_test_redis_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_test_redis_process PUBLIC absl::status absl::statusor absl::strings
                      absl::time PRIVATE PkgConfig::HIREDIS)
rbplan_set_warnings(rbplan_test_redis_process)

# A SessionBackend that injects faults into a real engine on a schedule
# (tests/store/fault_injection_test.cc).
add_library(rbplan_test_fault_injecting_backend STATIC fault_injecting_backend.cc)
target_include_directories(rbplan_test_fault_injecting_backend PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_test_fault_injecting_backend PUBLIC rbplan_server_store)
rbplan_set_warnings(rbplan_test_fault_injecting_backend)

# Test support shared by the suites that talk to a live server: the one
# launcher of rbplan-server (tests/integration, tests/clients, tests/sim).
if(NOT TARGET rbplan-server)
  return()
endif()

add_library(rbplan_test_server_process STATIC server_process.cc)
target_include_directories(rbplan_test_server_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_test_server_process PUBLIC gRPC::grpc++ GTest::gtest absl::status
                      absl::statusor absl::strings absl::time)
# The build's server; $RBPLAN_SERVER_BINARY overrides it at run time.
target_compile_definitions(rbplan_test_server_process
                           PRIVATE RBPLAN_SERVER_BINARY="$<TARGET_FILE:rbplan-server>")
rbplan_set_warnings(rbplan_test_server_process)
