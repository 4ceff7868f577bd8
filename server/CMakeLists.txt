# The server layer (docs/ARCHITECTURE.md, "The server's rooms"): the program,
# the service and the session manager in this folder; the rooms by job below
# it. rbplan_server_store is the store room (the SessionStore interface, the
# in-memory store, the durable stores and their codec) on the wire layer;
# rbplan_server_lib is everything else; rbplan-server is the program.
find_package(prometheus-cpp CONFIG REQUIRED)
# The durable session stores: SQLite (CMake's own module) and hiredis
# (Debian ships its pkg-config file, no CMake package).
find_package(SQLite3 REQUIRED)
# SHA-256 and constant-time comparison of bearer tokens (gRPC links it too).
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

add_library(rbplan_server_store STATIC
  store/crc32c.cc
  store/durable_session_store.cc
  store/in_memory_session_store.cc
  store/redis_connection.cc
  store/redis_session_backend.cc
  store/session_listing.cc
  store/session_snapshot_codec.cc
  store/session_store_factory.cc
  store/sqlite_session_backend.cc
  store/store_reachability_probe.cc)
target_include_directories(rbplan_server_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_server_store
  PUBLIC rbplan_wire rbplan_core rbplan_proto absl::status absl::statusor absl::strings
         absl::synchronization absl::time
  PRIVATE SQLite::SQLite3 PkgConfig::HIREDIS OpenSSL::SSL OpenSSL::Crypto)
rbplan_set_warnings(rbplan_server_store)

add_library(rbplan_server_lib STATIC
  # admission: session counts, the memory budget, quotas.
  admission/principal_quotas.cc
  admission/session_admission.cc
  admission/session_limits.cc
  # auth: who a call comes from.
  auth/authenticator.cc
  # metrics: the Prometheus exposition.
  metrics/server_metrics.cc
  # network: the edge (listener, TLS, reactors, reflection, the watchdog).
  network/byte_buffer_conversion.cc
  network/call_principal.cc
  network/connection_listener.cc
  network/in_flight_calls.cc
  network/open_files_limit.cc
  network/reflection_service.cc
  network/run_stream_reactor.cc
  network/stream_watchdog.cc
  network/tls_options.cc
  # scheduling: the fair queue, the workers, the per-session scheduler, the
  # budget rule.
  scheduling/fair_queue.cc
  scheduling/plan_budget.cc
  scheduling/session_scheduler.cc
  scheduling/worker_pool.cc
  # work: what runs on a worker (build, update, plan, dump).
  work/session_work.cc
  # The program, the service and the manager.
  planning_service.cc
  rbplan_server.cc
  server_options.cc
  session_manager.cc)
target_include_directories(rbplan_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_server_lib
  PUBLIC rbplan_server_store rbplan_wire rbplan_plugins rbplan_core rbplan_proto
         rbplan_reflection_proto
         gRPC::grpc++ prometheus-cpp::core prometheus-cpp::pull
         absl::status absl::statusor absl::strings absl::synchronization absl::time
  PRIVATE OpenSSL::Crypto)
rbplan_set_warnings(rbplan_server_lib)

add_executable(rbplan-server main.cc)
target_link_libraries(rbplan-server PRIVATE rbplan_server_lib rbplan_command_line absl::flags absl::flags_parse
                      absl::flags_usage)
rbplan_set_warnings(rbplan-server)
