# The true world of a scenario and the tools that drive planners with it.
add_library(rbplan_world STATIC world.cc)
target_link_libraries(rbplan_world PUBLIC rbplan_core)
rbplan_set_warnings(rbplan_world)

add_executable(rbplan-episode episode_main.cc)
target_link_libraries(rbplan-episode PRIVATE rbplan_world rbplan_core absl::flags
                      absl::flags_parse absl::flags_usage)
rbplan_set_warnings(rbplan-episode)
