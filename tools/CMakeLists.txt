# Tools beside the library (in the manner of LevelDB's bench tools): plain
# executables, not Google Benchmark programs and not tests. Add to the root
# CMakeLists.txt with add_subdirectory(tools).
add_executable(rbplan_planner_sweep planner_sweep.cc)
target_link_libraries(rbplan_planner_sweep PRIVATE rbplan_experiments rbplan_command_line
                      absl::flags absl::flags_parse absl::flags_usage absl::str_format)
rbplan_set_warnings(rbplan_planner_sweep)

add_executable(rbplan_budget_floor budget_floor.cc)
target_link_libraries(rbplan_budget_floor PRIVATE rbplan_core rbplan_command_line absl::flags
                      absl::flags_parse)
rbplan_set_warnings(rbplan_budget_floor)
