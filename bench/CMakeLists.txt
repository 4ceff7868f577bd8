# Google Benchmark programs for the hot paths; not run by ctest (speed is
# measured here, never in timed tests).
file(GLOB RBPLAN_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(bench_source ${RBPLAN_BENCHES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE rbplan_core rbplan_command_line benchmark::benchmark)
  # The stored-session codec is the store room's.
  if(bench_name STREQUAL "session_snapshot")
    target_link_libraries(${bench_name} PRIVATE rbplan_server_store)
  endif()
  rbplan_set_warnings(${bench_name})
endforeach()
# The floor's primitives are measured as the model's likelihood is built
# (core/CMakeLists.txt): sqrt and selects vectorize.
if(TARGET filter_floor)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/filter_floor.cc
                              PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
