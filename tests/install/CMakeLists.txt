# Installing rbplan the ways a user would (README "Install", docs/CLIENTS.md):
# a CMake prefix and a project outside the tree built against it, the Python
# package in a virtual environment, the Node package from its tarball; and
# the one version everywhere. Each client test starts its own server on a
# free loopback port (tests/clients/with_server.py). The .deb is tested in a
# container, by tests/package/deb_test.sh (.ci/run), not here.
set(python /usr/bin/python3)  # the one interpreter that sees Debian's python3-grpcio
set(with_server ${PROJECT_SOURCE_DIR}/tests/clients/with_server.py)

# Every installed program says the project's version.
foreach(program rbplan-server rbplan rbplan-sim rbplan-load rbplan-experiments rbplan-model-check)
  add_test(NAME version.${program} COMMAND $<TARGET_FILE:${program}> --version)
  string(REPLACE "." "\\." version_regex ${PROJECT_VERSION})
  set_tests_properties(version.${program} PROPERTIES
                       PASS_REGULAR_EXPRESSION "^${program} ${version_regex}\n$" LABELS install
                       TIMEOUT 30)
endforeach()

# The packages' metadata and the changelog carry that version too.
add_test(NAME version.consistent
         COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/check_versions.py
                 --version ${PROJECT_VERSION} --root ${PROJECT_SOURCE_DIR})
set_tests_properties(version.consistent PROPERTIES LABELS install TIMEOUT 30)

# cmake --install of this build into a fresh prefix: the layout, public
# headers only (and all they include), the CMake package's files, pkg-config.
set(install_prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
add_test(NAME install.prefix
         COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/check_install.py
                 --build ${PROJECT_BINARY_DIR} --prefix ${install_prefix}
                 --cmake ${CMAKE_COMMAND} --version ${PROJECT_VERSION})
set_tests_properties(install.prefix PROPERTIES LABELS install TIMEOUT 120
                     FIXTURES_SETUP rbplan_prefix)

# tests/consumer, configured against that prefix only, built, and run against
# a server: rbplan::client over the wire, rbplan::core in process.
set(consumer_launcher)
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(consumer_launcher --compiler-launcher ${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
add_test(NAME install.consumer
         COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.py
                 --source ${PROJECT_SOURCE_DIR}/tests/consumer --prefix ${install_prefix}
                 --build ${CMAKE_CURRENT_BINARY_DIR}/consumer --cmake ${CMAKE_COMMAND}
                 --cxx ${CMAKE_CXX_COMPILER} ${consumer_launcher}
                 --server-binary $<TARGET_FILE:rbplan-server> --with-server ${with_server})
set_tests_properties(install.consumer PROPERTIES LABELS install TIMEOUT 300
                     FIXTURES_REQUIRED rbplan_prefix)

# examples/light_dark_plugin built out of tree against the prefix, the way a
# model's author builds one (docs/MODELS.md), and checked by the installed
# rbplan-model-check.
add_test(NAME install.plugin_example
         COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/plugin_example_test.py
                 --source ${PROJECT_SOURCE_DIR}/examples/light_dark_plugin
                 --prefix ${install_prefix} --build ${CMAKE_CURRENT_BINARY_DIR}/plugin_example
                 --cmake ${CMAKE_COMMAND} --cxx ${CMAKE_CXX_COMPILER} ${consumer_launcher})
set_tests_properties(install.plugin_example PROPERTIES LABELS install TIMEOUT 300
                     FIXTURES_REQUIRED rbplan_prefix)

# pip install --no-build-isolation client/python into a fresh virtual
# environment on Debian's grpcio; its episode example run from there.
add_test(NAME install.python_package
         COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/python_package_test.py
                 --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/python
                 --version ${PROJECT_VERSION} --server-binary $<TARGET_FILE:rbplan-server>
                 --with-server ${with_server})
set_tests_properties(install.python_package PROPERTIES LABELS install TIMEOUT 240)

# npm pack, npm install of the tarball into a fresh project, its example run
# from node_modules. The registry (or npm's cache, which clients.node_install
# fills) provides @grpc/grpc-js.
find_program(RBPLAN_NPM npm)
if(NOT RBPLAN_NPM)
  set(RBPLAN_NPM npm)  # the test then fails with "not found", loudly
endif()
add_test(NAME install.node_package
         COMMAND ${python} ${CMAKE_CURRENT_SOURCE_DIR}/node_package_test.py
                 --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/node
                 --version ${PROJECT_VERSION} --npm ${RBPLAN_NPM}
                 --server-binary $<TARGET_FILE:rbplan-server> --with-server ${with_server})
set_tests_properties(install.node_package PROPERTIES LABELS install TIMEOUT 420
                     FIXTURES_REQUIRED node_modules)
