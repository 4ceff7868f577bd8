# Client tests. Each one that needs a server starts its own rbplan-server on a
# free loopback port (--port 0) and stops it when done: the C++ suite through
# tests/support/server_process.cc, the script-driven ones through with_server.py.

# Needs no server: conversions, config helpers, CLI parsing.
add_executable(rbplan_client_helpers_test client_helpers_test.cc)
target_link_libraries(rbplan_client_helpers_test PRIVATE rbplan_cli_commands GTest::gtest
                      GTest::gmock GTest::gtest_main)
rbplan_set_warnings(rbplan_client_helpers_test)
gtest_discover_tests(rbplan_client_helpers_test TEST_PREFIX clients. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 60 LABELS clients)

# rbplan-load's histogram, options, report and observation encoding (no server needed).
foreach(load_test load_histogram_test load_report_test load_observation_test)
  add_executable(rbplan_${load_test} ${load_test}.cc)
  target_link_libraries(rbplan_${load_test} PRIVATE rbplan_load_lib GTest::gtest GTest::gmock
                        GTest::gtest_main)
  rbplan_set_warnings(rbplan_${load_test})
  gtest_discover_tests(rbplan_${load_test} TEST_PREFIX clients. DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 60 LABELS clients)
endforeach()
# It reads client/load/sar-corridor-8.json from the source tree.
target_compile_definitions(rbplan_load_observation_test PRIVATE
                           RBPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT TARGET rbplan-server)
  # A checkout without server/ cannot run the client tests; say so with a
  # failing test rather than letting the suite shrink silently.
  message(WARNING "rbplan-server target missing: the client tests that need a server fail")
  add_test(NAME clients.server_missing COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(clients.server_missing PROPERTIES LABELS clients)
  return()
endif()

set(python /usr/bin/python3)  # the one interpreter that sees Debian's python3-grpcio
set(launcher ${python} ${CMAKE_CURRENT_SOURCE_DIR}/with_server.py
    --server-binary $<TARGET_FILE:rbplan-server>
    # Metrics off: their default port is fixed, and tests run in parallel.
    --server-arg=--metrics-port=-1 --server-arg=--workers=2 --timeout 120)

# The C++ client library against a live server (one server for the suite).
add_executable(rbplan_client_library_test client_library_test.cc)
target_link_libraries(rbplan_client_library_test PRIVATE rbplan_client rbplan_test_server_process
                      GTest::gtest GTest::gmock GTest::gtest_main)
add_dependencies(rbplan_client_library_test rbplan-server)
rbplan_set_warnings(rbplan_client_library_test)
add_test(NAME clients.cpp_library COMMAND rbplan_client_library_test)
set_tests_properties(clients.cpp_library PROPERTIES TIMEOUT 180 LABELS clients)

# The rbplan CLI through a session's whole life, JSON output parsed.
add_test(NAME clients.cli
         COMMAND ${launcher} --expect "^[0-9]+ passed, 0 failed$" --
                 ${python} ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py
                 --rbplan $<TARGET_FILE:rbplan> --server {address})
set_tests_properties(clients.cli PROPERTIES TIMEOUT 180 LABELS clients)

set(episode_expect --expect "^session sessions/" --expect "^step 1: action "
    --expect "^step 2: action " --expect "^step 3: action " --expect "^outcome: ")

# Python: stubs from the build (rbplan_python_stubs), Debian's grpcio.
if(TARGET rbplan_python_stubs)
  set(python_episode ${PROJECT_SOURCE_DIR}/client/python/examples/episode.py)
  foreach(mode unary stream)
    set(mode_flag)
    if(mode STREQUAL "stream")
      # The stream run also passes the planner options (the server refuses
      # a session config it cannot read, so a wrong enum fails the test).
      set(mode_flag --stream --planner-preset paper --leaf-value zero --rollout-policy guided
          --condition-on-survival false)
    endif()
    add_test(NAME clients.python_episode_${mode}
             COMMAND ${launcher} ${episode_expect} --
                     ${python} ${python_episode} --server {address} --steps 3 --iterations 10
                     --particles 50 --stubs ${RBPLAN_PYTHON_STUBS_DIR} ${mode_flag})
    set_tests_properties(clients.python_episode_${mode} PROPERTIES TIMEOUT 180 LABELS clients)
  endforeach()
  # Keepalive options passed, the Run step watchdog and keepalive against a
  # frozen server (the script starts and SIGSTOPs its own server).
  add_test(NAME clients.python_client
           COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/python_client_test.py
                   --server-binary $<TARGET_FILE:rbplan-server> --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  set_tests_properties(clients.python_client PROPERTIES TIMEOUT 180 LABELS clients)
endif()

# Node: packages installed from package-lock.json into the build tree by a
# setup test (npm ci; a failure fails every Node test, it never skips them).
find_program(RBPLAN_NODE node)
set(node_prefix ${CMAKE_CURRENT_BINARY_DIR}/node)
add_test(NAME clients.node_install
         COMMAND bash ${PROJECT_SOURCE_DIR}/client/node/install.sh ${node_prefix})
set_tests_properties(clients.node_install PROPERTIES TIMEOUT 400 FIXTURES_SETUP node_modules
                     LABELS clients)
if(NOT RBPLAN_NODE)
  set(RBPLAN_NODE node)  # the tests then fail with "not found", loudly
endif()
set(node_episode ${PROJECT_SOURCE_DIR}/client/node/examples/episode.js)
foreach(mode unary stream)
  set(mode_flag)
  if(mode STREQUAL "stream")
    set(mode_flag --stream --planner-preset paper --leaf-value zero --rollout-policy guided
        --condition-on-survival false)
  endif()
  add_test(NAME clients.node_episode_${mode}
           COMMAND ${launcher} ${episode_expect} --
                   ${RBPLAN_NODE} ${node_episode} --server {address} --steps 3 --iterations 10
                   --particles 50 ${mode_flag})
  set_tests_properties(clients.node_episode_${mode} PROPERTIES TIMEOUT 180
                       FIXTURES_REQUIRED node_modules LABELS clients
                       ENVIRONMENT "NODE_PATH=${node_prefix}/node_modules")
endforeach()

# The same for the Node client (its own server, SIGSTOPped).
add_test(NAME clients.node_client
         COMMAND ${RBPLAN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node_client_test.js
                 --server-binary $<TARGET_FILE:rbplan-server>)
set_tests_properties(clients.node_client PROPERTIES TIMEOUT 180 FIXTURES_REQUIRED node_modules
                     LABELS clients ENVIRONMENT "NODE_PATH=${node_prefix}/node_modules")

# TLS and mutual TLS for the Python and Node clients (library and examples),
# the rbplan CLI and rbplan-sim: the script makes its certificates with the
# openssl CLI and starts its own two servers (TLS, mutual TLS).
if(TARGET rbplan_python_stubs)
  # sim/ is added after tests/: its target is not defined yet, only known to come.
  if(EXISTS ${PROJECT_SOURCE_DIR}/sim/CMakeLists.txt)
    set(tls_sim_binary $<TARGET_FILE:rbplan-sim>)
  else()
    set(tls_sim_binary ${CMAKE_CURRENT_BINARY_DIR}/rbplan-sim-not-built)  # fails that check
  endif()
  add_test(NAME clients.tls
           COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/tls_clients_test.py
                   --server-binary $<TARGET_FILE:rbplan-server> --stubs ${RBPLAN_PYTHON_STUBS_DIR}
                   --rbplan $<TARGET_FILE:rbplan> --rbplan-sim ${tls_sim_binary}
                   --rbplan-load $<TARGET_FILE:rbplan-load> --node ${RBPLAN_NODE})
  set_tests_properties(clients.tls PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED node_modules
                       LABELS clients ENVIRONMENT "NODE_PATH=${node_prefix}/node_modules")
endif()

# rbplan-load end to end: a bounded call count in each mode, the JSON report
# checked, and the exit code of a breached --max-p99 SLO.
add_test(NAME clients.load
         COMMAND ${launcher} --expect "^[0-9]+ passed, 0 failed$" --
                 ${python} ${CMAKE_CURRENT_SOURCE_DIR}/load_test.py
                 --rbplan-load $<TARGET_FILE:rbplan-load> --server {address})
set_tests_properties(clients.load PROPERTIES TIMEOUT 300 LABELS clients)

# Every client on a model plug-in (issue 27, item 3; docs/CLIENTS.md,
# Plug-in models): with_server.py --model-plugin copies the light-dark
# example into a fresh 0755 directory and serves it (--model-plugin-dir),
# the same way for the C++ library, Python, Node and the CLI. Each lists the
# plug-in, opens a light-dark session with parameters, updates it with a
# flat observation, plans, reads the belief, runs a Run stream (the
# libraries) and checks a refusal naming the parameter. tests/plugins/ is
# added after this folder: the target is named, not tested for.
set(plugin_launcher ${launcher} --model-plugin $<TARGET_FILE:rbplan_example_light_dark>)
set(plugin_expect --expect "^[0-9]+ passed, 0 failed$")

add_executable(rbplan_client_plugin_test client_plugin_test.cc)
target_link_libraries(rbplan_client_plugin_test PRIVATE rbplan_client GTest::gtest GTest::gmock
                      GTest::gtest_main)
rbplan_set_warnings(rbplan_client_plugin_test)
# Building the test builds what it runs against.
add_dependencies(rbplan_client_plugin_test rbplan-server rbplan_example_light_dark)
add_test(NAME clients.plugin_cpp
         COMMAND ${plugin_launcher} --expect "^\\[  PASSED  \\] [0-9]+ tests?\\.$" --
                 $<TARGET_FILE:rbplan_client_plugin_test>)
set_tests_properties(clients.plugin_cpp PROPERTIES TIMEOUT 180 LABELS clients)

add_test(NAME clients.plugin_cli
         COMMAND ${plugin_launcher} ${plugin_expect} --
                 ${python} ${CMAKE_CURRENT_SOURCE_DIR}/plugin_cli_test.py
                 --rbplan $<TARGET_FILE:rbplan> --server {address})
set_tests_properties(clients.plugin_cli PROPERTIES TIMEOUT 180 LABELS clients)

if(TARGET rbplan_python_stubs)
  add_test(NAME clients.plugin_python
           COMMAND ${plugin_launcher} ${plugin_expect} --
                   ${python} ${CMAKE_CURRENT_SOURCE_DIR}/plugin_python_test.py
                   --server {address} --stubs ${RBPLAN_PYTHON_STUBS_DIR})
  set_tests_properties(clients.plugin_python PROPERTIES TIMEOUT 180 LABELS clients)
endif()

add_test(NAME clients.plugin_node
         COMMAND ${plugin_launcher} ${plugin_expect} --
                 ${RBPLAN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/plugin_node_test.js
                 --server {address})
set_tests_properties(clients.plugin_node PROPERTIES TIMEOUT 180 FIXTURES_REQUIRED node_modules
                     LABELS clients ENVIRONMENT "NODE_PATH=${node_prefix}/node_modules")

# Everything the four plug-in client tests run: `ninja rbplan_client_plugin_tests`.
add_custom_target(rbplan_client_plugin_tests)
add_dependencies(rbplan_client_plugin_tests rbplan_client_plugin_test rbplan-server rbplan
                 rbplan_example_light_dark)
if(TARGET rbplan_python_stubs)
  add_dependencies(rbplan_client_plugin_tests rbplan_python_stubs)
endif()
