# rbplan-experiments end to end: the --quick pipeline runs every experiment on
# a few episodes and checks its own CSVs (row counts, finite numbers); the
# script below also checks that every expected file is there. No timing is
# asserted. (The target is defined in sim/, which the root adds after tests/,
# hence the test on the source rather than on the target.)
if(EXISTS ${PROJECT_SOURCE_DIR}/sim/experiments/experiments_main.cc)
  add_test(NAME rbplan_experiments_quick
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:rbplan-experiments>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/quick_results
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_quick.cmake)
  set_tests_properties(rbplan_experiments_quick PROPERTIES TIMEOUT 300)
endif()
