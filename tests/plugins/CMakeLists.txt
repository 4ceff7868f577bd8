# Model plug-ins (issue 27, docs/MODELS.md): the loader's checks, the ABI
# check, parameter schemas and the contract checker, on real shared
# libraries built here: the example light-dark plug-in and fixtures that
# each break one rule (fixture_plugin.cc).
include(GoogleTest)

# The example, built in-tree from its source (tests/install builds it out of
# tree against the installed package too).
add_library(rbplan_example_light_dark MODULE
            ${PROJECT_SOURCE_DIR}/examples/light_dark_plugin/light_dark.cc)
target_link_libraries(rbplan_example_light_dark PRIVATE rbplan_model_plugin)
set_target_properties(rbplan_example_light_dark PROPERTIES CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
rbplan_set_warnings(rbplan_example_light_dark)

set(RBPLAN_PLUGIN_FIXTURES
    line wrong_abi missing_function no_entry nondeterministic shared_state nan accepts_nan
    bad_default huge_shape angle views wrong_views wrong_likelihood partial_views v1_table
    short_table)
set(fixture_paths)
set(fixture_targets)
foreach(fixture ${RBPLAN_PLUGIN_FIXTURES})
  add_library(rbplan_fixture_${fixture} MODULE fixture_plugin.cc)
  string(TOUPPER ${fixture} upper)
  if(NOT fixture STREQUAL "line")
    string(REPLACE "_" "-" dashed ${fixture})
    target_compile_definitions(rbplan_fixture_${fixture} PRIVATE RBPLAN_FIXTURE_${upper}
                               RBPLAN_FIXTURE_NAME="line-${dashed}")
  endif()
  target_link_libraries(rbplan_fixture_${fixture} PRIVATE rbplan_model_plugin)
  set_target_properties(rbplan_fixture_${fixture} PROPERTIES CXX_VISIBILITY_PRESET hidden)
  list(APPEND fixture_paths "RBPLAN_FIXTURE_PATH_${upper}=\"$<TARGET_FILE:rbplan_fixture_${fixture}>\"")
  list(APPEND fixture_targets rbplan_fixture_${fixture})
endforeach()

add_executable(rbplan_plugins_model_plugin_test model_plugin_test.cc)
target_link_libraries(rbplan_plugins_model_plugin_test PRIVATE rbplan_plugins GTest::gtest
                      GTest::gmock GTest::gtest_main)
target_compile_definitions(rbplan_plugins_model_plugin_test PRIVATE ${fixture_paths}
  RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>")
# The test loads them at run time: building it builds them.
add_dependencies(rbplan_plugins_model_plugin_test rbplan_example_light_dark ${fixture_targets})
rbplan_set_warnings(rbplan_plugins_model_plugin_test)
gtest_discover_tests(rbplan_plugins_model_plugin_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS "plugins")

# The light-dark plug-in in the core's filters and planners, against exact
# and many-particle references.
add_executable(rbplan_plugins_plugin_agent_test plugin_agent_test.cc)
target_link_libraries(rbplan_plugins_plugin_agent_test PRIVATE rbplan_plugins GTest::gtest
                      GTest::gmock GTest::gtest_main)
target_compile_definitions(rbplan_plugins_plugin_agent_test PRIVATE
  RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>"
  RBPLAN_FIXTURE_PATH_LINE="$<TARGET_FILE:rbplan_fixture_line>")
add_dependencies(rbplan_plugins_plugin_agent_test rbplan_example_light_dark rbplan_fixture_line)
rbplan_set_warnings(rbplan_plugins_plugin_agent_test)
gtest_discover_tests(rbplan_plugins_plugin_agent_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS "plugins")

# rbplan-model-check on the example passes, and on a broken fixture fails
# naming the broken rule.
add_test(NAME plugins.model_check_light_dark
         COMMAND rbplan-model-check $<TARGET_FILE:rbplan_example_light_dark> --param=dimension=12)
set_tests_properties(plugins.model_check_light_dark PROPERTIES LABELS plugins TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "all checks passed")
add_test(NAME plugins.model_check_refuses_nondeterminism
         COMMAND rbplan-model-check $<TARGET_FILE:rbplan_fixture_nondeterministic>)
set_tests_properties(plugins.model_check_refuses_nondeterminism PROPERTIES LABELS plugins
                     TIMEOUT 60 PASS_REGULAR_EXPRESSION "FAIL deterministic with a seed")

# The compiled-in twin of the light-dark plug-in (tests/support/light_dark_model)
# gives the plug-in's numbers: what makes bench/plugin_model a fair comparison.
add_executable(rbplan_plugins_light_dark_twin_test light_dark_twin_test.cc)
target_link_libraries(rbplan_plugins_light_dark_twin_test PRIVATE rbplan_plugins
                      rbplan_test_light_dark_model GTest::gtest GTest::gtest_main)
target_compile_definitions(rbplan_plugins_light_dark_twin_test PRIVATE
  RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>")
add_dependencies(rbplan_plugins_light_dark_twin_test rbplan_example_light_dark)
rbplan_set_warnings(rbplan_plugins_light_dark_twin_test)
gtest_discover_tests(rbplan_plugins_light_dark_twin_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS "plugins")
