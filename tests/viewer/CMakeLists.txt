# The episode viewer (docs/VIEWER.md) in headless Chromium (Debian's package
# chromium): pages written by rbplan-sim, the rbplan CLI and rbplan-episode,
# checked against the CSVs and JSON the same runs wrote. The server is
# started on a free loopback port by tests/clients/with_server.py.
if(NOT TARGET rbplan-server)
  add_test(NAME viewer.server_missing COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(viewer.server_missing PROPERTIES LABELS viewer)
  return()
endif()

add_test(NAME viewer.browser
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/clients/with_server.py
                 --server-binary $<TARGET_FILE:rbplan-server> --server-arg=--metrics-port=-1
                 --server-arg=--workers=2 --timeout 150
                 --expect "^7 passed, 0 failed$" --
                 /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py
                 --rbplan-sim $<TARGET_FILE:rbplan-sim> --rbplan $<TARGET_FILE:rbplan>
                 --rbplan-episode $<TARGET_FILE:rbplan-episode> --server {address}
                 --server-binary $<TARGET_FILE:rbplan-server>
                 --plugin $<TARGET_FILE:rbplan_example_light_dark>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/browser)
set_tests_properties(viewer.browser PROPERTIES TIMEOUT 180 LABELS viewer)

# The page's data without a browser: the JSON writer and the page template.
add_executable(rbplan_viewer_document_test viewer_document_test.cc)
target_link_libraries(rbplan_viewer_document_test PRIVATE rbplan_viewer GTest::gtest
                      GTest::gtest_main)
rbplan_set_warnings(rbplan_viewer_document_test)
gtest_discover_tests(rbplan_viewer_document_test TEST_PREFIX viewer. DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 60 LABELS viewer)
