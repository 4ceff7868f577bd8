# rbplan_server_lib: the gRPC service around the core (sessions, scheduling,
# limits, storage, metrics); rbplan-server: its main (flags, signals).
find_package(prometheus-cpp CONFIG REQUIRED)
# The durable session stores: SQLite (CMake's own module) and hiredis
# (Debian ships its pkg-config file, no CMake package).
find_package(SQLite3 REQUIRED)
# SHA-256 and constant-time comparison of bearer tokens (gRPC links it too).
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

add_library(rbplan_server_lib STATIC
  auth/authenticator.cc
  auth/principal_quotas.cc
  byte_buffer_conversion.cc
  call_principal.cc
  config_conversion.cc
  config_to_proto.cc
  connection_listener.cc
  fair_queue.cc
  in_flight_calls.cc
  in_memory_session_store.cc
  open_files_limit.cc
  plan_budget.cc
  planning_service.cc
  proto_time.cc
  rbplan_server.cc
  reflection_service.cc
  request_validation.cc
  result_conversion.cc
  run_stream_reactor.cc
  server_metrics.cc
  server_options.cc
  session_limits.cc
  session_manager.cc
  session_name.cc
  session_scheduler.cc
  store/crc32c.cc
  store/durable_session_store.cc
  store/redis_session_backend.cc
  store/session_snapshot_codec.cc
  store/session_store_factory.cc
  store/sqlite_session_backend.cc
  stream_watchdog.cc
  tls_options.cc
  utf8_validation.cc
  wire_decoding.cc
  worker_pool.cc)
target_include_directories(rbplan_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_server_lib
  PUBLIC rbplan_core rbplan_proto rbplan_reflection_proto gRPC::grpc++ prometheus-cpp::core prometheus-cpp::pull
         absl::status absl::statusor absl::strings absl::synchronization absl::time
  PRIVATE SQLite::SQLite3 PkgConfig::HIREDIS OpenSSL::Crypto)
rbplan_set_warnings(rbplan_server_lib)

add_executable(rbplan-server main.cc)
target_link_libraries(rbplan-server PRIVATE rbplan_server_lib rbplan_command_line absl::flags absl::flags_parse
                      absl::flags_usage)
rbplan_set_warnings(rbplan-server)
