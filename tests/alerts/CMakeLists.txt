# The Prometheus rules and configuration of deploy/prometheus/ (docs/
# OPERATIONS.md, "Alerts"): promtool (Debian's package prometheus) checks
# them and runs their unit tests; a live rbplan-server shows that every
# series they use is one the server exports.
set(rbplan_prometheus_dir ${PROJECT_SOURCE_DIR}/deploy/prometheus)
find_program(RBPLAN_PROMTOOL promtool PATHS /usr/bin)
if(NOT RBPLAN_PROMTOOL)
  message(WARNING "promtool missing (apt-get install prometheus): the alert rule tests fail")
  add_test(NAME alerts.promtool_missing COMMAND ${CMAKE_COMMAND} -E false)
  set_tests_properties(alerts.promtool_missing PROPERTIES LABELS alerts)
  return()
endif()

add_test(NAME alerts.check_rules
         COMMAND ${RBPLAN_PROMTOOL} check rules ${rbplan_prometheus_dir}/rbplan-rules.yml)
add_test(NAME alerts.check_config
         COMMAND ${RBPLAN_PROMTOOL} check config ${rbplan_prometheus_dir}/prometheus.yml)
add_test(NAME alerts.promtool_test
         COMMAND ${RBPLAN_PROMTOOL} test rules ${rbplan_prometheus_dir}/rbplan-rules.test.yml
         WORKING_DIRECTORY ${rbplan_prometheus_dir})
set_tests_properties(alerts.check_rules alerts.check_config alerts.promtool_test PROPERTIES
                     LABELS alerts TIMEOUT 60)

if(TARGET rbplan-server)
  add_test(NAME alerts.series_exported
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/series_exported_test.py
                   --server-binary $<TARGET_FILE:rbplan-server> --rbplan $<TARGET_FILE:rbplan>
                   --rules ${rbplan_prometheus_dir}/rbplan-rules.yml)
  set_tests_properties(alerts.series_exported PROPERTIES LABELS alerts TIMEOUT 60)
endif()
