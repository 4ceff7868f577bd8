# rbplan-sim's tests: the true world against the core model (no server), the
# remote driver against a live rbplan-server (C++), and the binary end to end
# (a script through tests/clients/with_server.py). Servers are started by the
# tests on free loopback ports and stopped when done.
include(GoogleTest)

add_executable(rbplan_sim_world_test world_test.cc)
target_link_libraries(rbplan_sim_world_test PRIVATE rbplan_sim_lib GTest::gtest GTest::gtest_main)
rbplan_set_warnings(rbplan_sim_world_test)
gtest_discover_tests(rbplan_sim_world_test TEST_PREFIX sim. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS sim)

# The map family of the planner experiments (sim/maps) and the guided policy.
add_executable(rbplan_sim_map_family_test map_family_test.cc)
target_link_libraries(rbplan_sim_map_family_test PRIVATE rbplan_world GTest::gtest GTest::gtest_main)
rbplan_set_warnings(rbplan_sim_map_family_test)
gtest_discover_tests(rbplan_sim_map_family_test TEST_PREFIX sim. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS sim)

# The search-and-rescue map family (world/maps/search_rescue_maps.h).
add_executable(rbplan_sim_search_rescue_maps_test search_rescue_maps_test.cc)
target_link_libraries(rbplan_sim_search_rescue_maps_test PRIVATE rbplan_world GTest::gtest
                      GTest::gtest_main)
rbplan_set_warnings(rbplan_sim_search_rescue_maps_test)
gtest_discover_tests(rbplan_sim_search_rescue_maps_test TEST_PREFIX sim. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS sim)

# The true world of a plug-in model (world/models/plugin/) against the
# light-dark example's closed form, and the line fixtures' edge cases. The
# plug-ins are tests/plugins/' targets, loaded at run time: building the test
# builds them.
add_executable(rbplan_sim_plugin_world_test plugin_world_test.cc)
target_link_libraries(rbplan_sim_plugin_world_test PRIVATE rbplan_world rbplan_plugins GTest::gtest
                      GTest::gmock GTest::gtest_main)
target_compile_definitions(rbplan_sim_plugin_world_test PRIVATE
  RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>"
  RBPLAN_FIXTURE_PATH_LINE="$<TARGET_FILE:rbplan_fixture_line>"
  RBPLAN_FIXTURE_PATH_NAN="$<TARGET_FILE:rbplan_fixture_nan>"
  RBPLAN_FIXTURE_PATH_ANGLE="$<TARGET_FILE:rbplan_fixture_angle>")
add_dependencies(rbplan_sim_plugin_world_test rbplan_example_light_dark rbplan_fixture_line
                 rbplan_fixture_nan rbplan_fixture_angle)
rbplan_set_warnings(rbplan_sim_plugin_world_test)
gtest_discover_tests(rbplan_sim_plugin_world_test TEST_PREFIX sim. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS "sim;plugins")

# The models of rbplan-sim and rbplan-load (client/model_catalog.h): the
# built-in ones plus a plug-in directory's, codec and world together.
add_executable(rbplan_sim_model_catalog_test model_catalog_test.cc)
target_link_libraries(rbplan_sim_model_catalog_test PRIVATE rbplan_sim_lib GTest::gtest GTest::gmock
                      GTest::gtest_main)
target_compile_definitions(rbplan_sim_model_catalog_test PRIVATE
  RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>"
  RBPLAN_FIXTURE_PATH_WRONG_ABI="$<TARGET_FILE:rbplan_fixture_wrong_abi>")
add_dependencies(rbplan_sim_model_catalog_test rbplan_example_light_dark rbplan_fixture_wrong_abi)
rbplan_set_warnings(rbplan_sim_model_catalog_test)
gtest_discover_tests(rbplan_sim_model_catalog_test TEST_PREFIX sim. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS "sim;plugins")

if(NOT TARGET rbplan-server)
  message(WARNING "rbplan-server target missing: the simulator tests that need a server fail")
  add_test(NAME sim.server_missing COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(sim.server_missing PROPERTIES LABELS sim)
  return()
endif()

# The launchers are shared, not copied: the C++ one is tests/support/'s, the
# script one is run from tests/clients/.
add_executable(rbplan_sim_remote_test remote_episode_test.cc)
# The wire layer's config conversion (the server's own) builds the
# in-process reference agent.
target_link_libraries(rbplan_sim_remote_test PRIVATE rbplan_sim_lib rbplan_wire
                      rbplan_test_server_process GTest::gtest GTest::gtest_main)
add_dependencies(rbplan_sim_remote_test rbplan-server)
rbplan_set_warnings(rbplan_sim_remote_test)
# One server for the whole binary (SetUpTestSuite): run it as one test.
add_test(NAME sim.remote_episode COMMAND rbplan_sim_remote_test)
set_tests_properties(sim.remote_episode PROPERTIES TIMEOUT 300 LABELS sim)

add_test(NAME sim.cli
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/clients/with_server.py
                 --server-binary $<TARGET_FILE:rbplan-server> --server-arg=--metrics-port=-1
                 --server-arg=--workers=2 --timeout 280
                 --expect "^[0-9]+ passed, 0 failed$" --
                 /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_cli_test.py
                 --rbplan-sim $<TARGET_FILE:rbplan-sim> --server {address})
set_tests_properties(sim.cli PROPERTIES TIMEOUT 300 LABELS sim)

# rbplan-sim and rbplan-load on a plug-in model, end to end: the script
# copies the light-dark plug-in into a directory of its own, starts
# rbplan-server --model-plugin-dir on loopback and plays short episodes
# with --model-plugin-dir (tests/sim/sim_plugin_test.py). The plug-in is a
# MODULE of the default build; building the test's programs builds it too.
add_test(NAME sim.plugin_model
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_plugin_test.py
                 --rbplan-sim $<TARGET_FILE:rbplan-sim> --rbplan-load $<TARGET_FILE:rbplan-load>
                 --server-binary $<TARGET_FILE:rbplan-server>
                 --plugin $<TARGET_FILE:rbplan_example_light_dark>)
# The script's exit code is the verdict (non-zero on any failed check).
set_tests_properties(sim.plugin_model PROPERTIES TIMEOUT 300 LABELS "sim;plugins")

# rbplan-sim against a server that freezes (SIGSTOP mid-episode: the step
# watchdog fires, the episode resumes on its session) and one that restarts
# (kill -9, a new server on the same port: the episode fails with its steps
# written, the next ones play). The script manages its own servers.
if(TARGET rbplan_python_stubs)
  add_test(NAME sim.resilience
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_resilience_test.py
                   --rbplan-sim $<TARGET_FILE:rbplan-sim>
                   --server-binary $<TARGET_FILE:rbplan-server>
                   --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  set_tests_properties(sim.resilience PROPERTIES TIMEOUT 400 LABELS sim)
else()
  add_test(NAME sim.resilience_needs_python_stubs COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(sim.resilience_needs_python_stubs PROPERTIES LABELS sim)
endif()
