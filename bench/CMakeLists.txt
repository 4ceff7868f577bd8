# Google Benchmark programs for the hot paths; not run by ctest (speed is
# measured here, never in timed tests).
file(GLOB RBPLAN_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(bench_source ${RBPLAN_BENCHES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  # The plug-in against its compiled-in twin needs the example plug-in and
  # the twin, which tests/ defines.
  if(bench_name STREQUAL "plugin_model" AND NOT TARGET rbplan_example_light_dark)
    continue()
  endif()
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE rbplan_core rbplan_command_line benchmark::benchmark)
  # The stored-session codec is the store room's.
  if(bench_name STREQUAL "session_snapshot")
    target_link_libraries(${bench_name} PRIVATE rbplan_server_store)
  endif()
  # The light-dark plug-in, loaded at run time (building the bench builds
  # it), against its twin (tests/support/light_dark_model).
  if(bench_name STREQUAL "plugin_model")
    target_link_libraries(${bench_name} PRIVATE rbplan_plugins rbplan_test_light_dark_model)
    target_compile_definitions(${bench_name} PRIVATE
      RBPLAN_LIGHT_DARK_PATH="$<TARGET_FILE:rbplan_example_light_dark>")
    add_dependencies(${bench_name} rbplan_example_light_dark)
  endif()
  rbplan_set_warnings(${bench_name})
endforeach()
# The floor's primitives are measured as the model's likelihood is built
# (core/CMakeLists.txt): sqrt and selects vectorize.
if(TARGET filter_floor)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/filter_floor.cc
                              PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
