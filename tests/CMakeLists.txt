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

# Support shared by the suites below (the rbplan-server launcher).
add_subdirectory(support)

# Service-side suites (unit tests of the server's parts, integration tests
# over loopback gRPC, client examples) live in their own folders.
foreach(suite server integration clients sim experiments)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
