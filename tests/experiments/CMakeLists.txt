# rbplan-experiments end to end: the --quick pipeline runs every experiment on
# a few episodes and checks its own CSVs (row counts, finite numbers); the
# script below also checks that every expected file is there. No timing is
# asserted. (The target is defined in sim/, which the root adds after tests/,
# hence the test on the source rather than on the target.)
if(EXISTS ${PROJECT_SOURCE_DIR}/sim/experiments/experiments_main.cc)
  add_test(NAME rbplan_experiments_quick
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:rbplan-experiments>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/quick_results
                   -DPLUGIN=$<TARGET_FILE:rbplan_example_light_dark>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_quick.cmake)
  set_tests_properties(rbplan_experiments_quick PROPERTIES TIMEOUT 300)
endif()

# The planner-quality test (issue 25, item 7): paired closed-loop episodes on
# the held-out maps, fixed seeds and iteration caps, through the sweep's own
# episode loop (sim/experiments/closed_loop.h, PlayOnMaps). About 11 s in
# Release on the 2-core development machine.
include(GoogleTest)
add_executable(rbplan_planner_quality_test planner_quality_test.cc)
target_link_libraries(rbplan_planner_quality_test PRIVATE rbplan_experiments GTest::gtest
                      GTest::gtest_main)
rbplan_set_warnings(rbplan_planner_quality_test)
gtest_discover_tests(rbplan_planner_quality_test TEST_PREFIX experiments. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS experiments)
