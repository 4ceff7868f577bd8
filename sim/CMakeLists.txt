# The tools that drive planners with the true world (world/): the in-process
# episode, the experiments and the simulator client.

# The in-process agent's plans and beliefs as the viewer's data (--html).
add_library(rbplan_episode_viewer STATIC episode_viewer.cc)
target_link_libraries(rbplan_episode_viewer PUBLIC rbplan_world rbplan_wire rbplan_core rbplan_viewer)
rbplan_set_warnings(rbplan_episode_viewer)

add_executable(rbplan-episode episode_main.cc)
target_link_libraries(rbplan-episode PRIVATE rbplan_episode_viewer rbplan_world rbplan_core rbplan_command_line
                      absl::flags absl::flags_parse absl::flags_usage)
rbplan_set_warnings(rbplan-episode)

# rbplan-experiments: the paper's Section IV experiments (docs/RESULTS.md).
add_library(rbplan_experiments STATIC experiments/experiment_common.cc
            experiments/closed_loop.cc experiments/filter_experiments.cc
            experiments/planner_experiments.cc experiments/planner_spec.cc
            experiments/map_experiments.cc experiments/search_rescue_experiments.cc
            experiments/search_rescue_planning.cc experiments/plugin_experiments.cc)
target_link_libraries(rbplan_experiments PUBLIC rbplan_world rbplan_plugins rbplan_core)
rbplan_set_warnings(rbplan_experiments)
add_executable(rbplan-experiments experiments/experiments_main.cc)
target_link_libraries(rbplan-experiments PRIVATE rbplan_experiments rbplan_command_line
                      absl::flags absl::flags_parse absl::flags_usage)
rbplan_set_warnings(rbplan-experiments)

# rbplan-sim: the simulator client (the true world here, the belief and the
# planner on a server). The library holds everything but main, for tests/sim/.
add_library(rbplan_sim_lib STATIC
            remote_episode.cc
            sim_csv.cc
            sim_options.cc
            sim_report.cc
            sim_runner.cc
            sim_viewer.cc)
target_include_directories(rbplan_sim_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_sim_lib PUBLIC rbplan_world rbplan_wire rbplan_client rbplan_model_catalog rbplan_viewer absl::status
                      absl::statusor absl::strings absl::str_format absl::synchronization
                      absl::time)
rbplan_set_warnings(rbplan_sim_lib)

add_executable(rbplan-sim sim_main.cc)
target_link_libraries(rbplan-sim PRIVATE rbplan_sim_lib rbplan_client_tls_flags rbplan_command_line absl::flags absl::flags_parse
                      absl::flags_usage)
rbplan_set_warnings(rbplan-sim)
