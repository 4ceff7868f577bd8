# rbplan-load: the load tester (docs/ARCHITECTURE.md, Layers). Its library holds everything
# but main, so that the tests can check the histogram and the report without
# a process. It links rbplan_world (world/) for the simulated true world that
# makes the step and run modes' observations plausible; the rest talks to the
# server over the wire only, through rbplan_client.

add_library(rbplan_load_lib STATIC
            call_recorder.cc
            json_report.cc
            latency_histogram.cc
            load_driver.cc
            load_options.cc
            load_report.cc
            observation_encoding.cc
            proc_status.cc
            session_workload.cc
            text_report.cc
            world_workloads.cc)
target_link_libraries(rbplan_load_lib PUBLIC rbplan_client rbplan_json_writer rbplan_wire
                      rbplan_world rbplan_model_catalog absl::status absl::statusor absl::strings absl::str_format
                      absl::time)
rbplan_set_warnings(rbplan_load_lib)

add_executable(rbplan-load main.cc)
target_link_libraries(rbplan-load PRIVATE rbplan_load_lib rbplan_client_tls_flags rbplan_command_line absl::flags
                      absl::flags_parse absl::flags_usage)
rbplan_set_warnings(rbplan-load)

# The gRPC overhead of a plan (docs/PERFORMANCE.md): the same plan in process
# and over the wire. It needs the wire layer's SessionConfig → AgentConfig
# conversion to rebuild exactly the session's agent.
add_executable(rbplan-plan-overhead overhead_main.cc)
target_link_libraries(rbplan-plan-overhead PRIVATE rbplan_load_lib rbplan_client_tls_flags rbplan_wire
                      rbplan_core rbplan_command_line absl::flags absl::flags_parse
                      absl::flags_usage)
rbplan_set_warnings(rbplan-plan-overhead)
