include(GoogleTest)

# One test binary per file: tests/core/<name>_test.cc -> rbplan_<name>_test.
file(GLOB RBPLAN_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cc)
foreach(test_source ${RBPLAN_CORE_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(rbplan_${test_name} ${test_source})
  target_link_libraries(rbplan_${test_name} PRIVATE rbplan_core rbplan_command_line GTest::gtest
                        GTest::gmock GTest::gtest_main)
  rbplan_set_warnings(rbplan_${test_name})
  gtest_discover_tests(rbplan_${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The normal sampler bit for bit against an independent Python implementation
# of its specification (xoshiro256++, the ziggurat and its tables).
add_executable(rbplan_rng_dump core/tools/rng_dump.cc)
target_link_libraries(rbplan_rng_dump PRIVATE rbplan_core)
rbplan_set_warnings(rbplan_rng_dump)
add_test(NAME core.rng_reference
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/core/rng_reference_test.py
                 --dump $<TARGET_FILE:rbplan_rng_dump>
                 --header ${PROJECT_SOURCE_DIR}/core/math/ziggurat_tables.h)
set_tests_properties(core.rng_reference PROPERTIES TIMEOUT 300 LABELS core)

# The layering of docs/ARCHITECTURE.md ("Invariants"): no include runs up a
# layer or across the server's rooms, the core includes no gRPC or protobuf,
# no citation of a document this repository does not hold. The checker's own
# test: a made-up tree with each offence fails, a clean one passes.
add_test(NAME layers.includes
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layers.checker_self_test
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --self-test)
set_tests_properties(layers.includes layers.checker_self_test PROPERTIES LABELS layers TIMEOUT 60)

# The README's first quick-start command, on this build: the demo starts its
# server, finds the address it listens on and plays one episode.
add_test(NAME demo.quickstart COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/demo.sh --iterations=50)
set_tests_properties(demo.quickstart PROPERTIES
                     ENVIRONMENT "RBPLAN_SKIP_BUILD=1;RBPLAN_BUILD_DIR=${PROJECT_BINARY_DIR}"
                     PASS_REGULAR_EXPRESSION "summary: 1 episode" LABELS demo TIMEOUT 300)

# Support shared by the suites below (the rbplan-server launcher).
add_subdirectory(support)

# Service-side suites (unit tests of the server's parts, integration tests
# over loopback gRPC, client examples) live in their own folders.
foreach(suite server store integration clients sim cluster experiments install viewer alerts
              plugins)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()

# The deployment files (docker/compose.cluster.yaml, deploy/k8s, the HAProxy
# config) against the real server: every flag they set exists and parses,
# ports and probes match, the grace periods cover the shutdown.
add_test(NAME deploy.manifests
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/container/manifests_test.py
                 $<TARGET_FILE:rbplan-server> $<TARGET_FILE:rbplan>)
set_tests_properties(deploy.manifests PROPERTIES LABELS deploy TIMEOUT 60)

# Every program's --help lists its own flags (absl's default found none of
# ours and printed "No flags matched").
set(RBPLAN_HELP_CASES
    "rbplan-server:--max_budget" "rbplan-sim:--budget_ms" "rbplan:--iterations"
    "rbplan-load:--concurrency" "rbplan-episode:--seed" "rbplan-experiments:--out"
    "rbplan_planner_sweep:--config" "rbplan_budget_floor:--budget"
    "rbplan-plan-overhead:--calls" "rbplan-model-check:--param")
# The programs are defined in directories configured after this one: the
# tests name them by generator expression, resolved once all exist.
foreach(help_case ${RBPLAN_HELP_CASES})
  string(REPLACE ":" ";" help_parts ${help_case})
  list(GET help_parts 0 help_program)
  list(GET help_parts 1 help_flag)
  add_test(NAME help.${help_program} COMMAND $<TARGET_FILE:${help_program}> --help)
  # absl exits with 1 after printing help: the output alone decides.
  set_tests_properties(help.${help_program} PROPERTIES
                       PASS_REGULAR_EXPRESSION "${help_flag} \\("
                       FAIL_REGULAR_EXPRESSION "No flags matched" LABELS help TIMEOUT 30)
endforeach()
