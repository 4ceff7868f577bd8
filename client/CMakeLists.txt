# client/: the C++ client library (rbplan_client), the rbplan CLI, and the
# build-time pieces of the Python and Node clients. The client library talks
# to the server over the wire only (docs/ARCHITECTURE.md, Layers): it depends
# on proto/, never on server/ or core/. The load tester also links world/
# (and so the core) for its simulated world, its overhead tool the wire layer.

add_library(rbplan_client STATIC
            conversions.cc
            planning_client.cc
            retry_policy.cc
            run_stream.cc
            session_config.cc
            tls_credentials.cc)
# Headers are included as "client/...", here and once installed.
target_include_directories(rbplan_client PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rbplan>)
target_link_libraries(rbplan_client PUBLIC rbplan_proto gRPC::grpc++ protobuf::libprotobuf
                      absl::status absl::statusor absl::strings absl::time absl::span)
target_compile_features(rbplan_client PUBLIC cxx_std_17)
rbplan_set_warnings(rbplan_client)

# The JSON writer of the load report and the viewer's document (the
# programs', not the client library's: it is not installed).
add_library(rbplan_json_writer STATIC json_writer.cc)
target_include_directories(rbplan_json_writer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_json_writer PUBLIC absl::strings absl::str_format)
target_compile_features(rbplan_json_writer PUBLIC cxx_std_17)
rbplan_set_warnings(rbplan_json_writer)

# The flags the client programs share: TLS (client/tls_flags.h) and the
# session's (client/session_flags.h). A program that does not call into
# session_flags.cc does not link its object, so it keeps its own flags of
# those names (rbplan-plan-overhead's --filter).
add_library(rbplan_client_tls_flags STATIC tls_flags.cc session_flags.cc)
target_link_libraries(rbplan_client_tls_flags PUBLIC rbplan_client absl::flags)
rbplan_set_warnings(rbplan_client_tls_flags)

# The CLI's commands live in a library so that tests can run them without a
# process per call.
add_library(rbplan_cli_commands STATIC cli/commands.cc cli/output.cc)
target_link_libraries(rbplan_cli_commands PUBLIC rbplan_client rbplan_viewer absl::str_format)
rbplan_set_warnings(rbplan_cli_commands)

add_executable(rbplan cli/main.cc)
target_link_libraries(rbplan PRIVATE rbplan_cli_commands rbplan_client_tls_flags rbplan_command_line absl::flags
                      absl::flags_parse absl::flags_usage)
rbplan_set_warnings(rbplan)

# The episode viewer's page, written by the CLI and the simulator (client/viewer/).
add_subdirectory(viewer)

# The models of the programs that hold true worlds (rbplan-sim, rbplan-load):
# the built-in codecs and worlds plus the plug-ins of --model-plugin-dir.
add_library(rbplan_model_catalog STATIC model_catalog.cc)
target_include_directories(rbplan_model_catalog PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_model_catalog PUBLIC rbplan_wire rbplan_world rbplan_plugins
                      absl::status absl::statusor absl::strings)
rbplan_set_warnings(rbplan_model_catalog)

# rbplan-load, the load tester (client/load/).
add_subdirectory(load)

# Python stubs: protoc's messages plus grpc_python_plugin's service stubs,
# generated into the build tree (never committed). Debian's python3-grpcio
# brings the runtime; grpc_tools is not needed.
find_program(RBPLAN_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(RBPLAN_GRPC_PYTHON_PLUGIN)
  set(python_out ${CMAKE_CURRENT_BINARY_DIR}/python)
  # Every file of the contract, so that a new .proto needs no edit here.
  file(GLOB rbplan_protos CONFIGURE_DEPENDS RELATIVE ${RBPLAN_PROTO_DIR}
       ${RBPLAN_PROTO_DIR}/rbplan/v1/*.proto)
  set(python_outputs)
  set(python_inputs)
  foreach(proto ${rbplan_protos})
    string(REGEX REPLACE "\\.proto$" "" stem ${proto})
    list(APPEND python_outputs ${python_out}/${stem}_pb2.py)
    list(APPEND python_inputs ${RBPLAN_PROTO_DIR}/${proto})
  endforeach()
  list(APPEND python_outputs ${python_out}/rbplan/v1/planning_service_pb2_grpc.py)
  # grpc.health.v1 cannot be generated under grpc/ for Python: that is the
  # grpcio package itself, which a namespace folder cannot extend. The copy
  # under grpc_health/v1/ gives the module path of the official
  # grpcio-health-checking package (same package and service names on the
  # wire), which takes precedence where it is installed.
  set(health_copy_dir ${CMAKE_CURRENT_BINARY_DIR}/python_proto)
  set(health_copy ${health_copy_dir}/grpc_health/v1/health.proto)
  list(APPEND python_outputs ${python_out}/grpc_health/v1/health_pb2.py
       ${python_out}/grpc_health/v1/health_pb2_grpc.py)
  add_custom_command(
    OUTPUT ${python_outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${python_out} ${health_copy_dir}/grpc_health/v1
    COMMAND ${CMAKE_COMMAND} -E copy ${RBPLAN_PROTO_DIR}/grpc/health/v1/health.proto ${health_copy}
    COMMAND protobuf::protoc -I${RBPLAN_PROTO_DIR} --python_out=${python_out}
            --grpc_python_out=${python_out}
            --plugin=protoc-gen-grpc_python=${RBPLAN_GRPC_PYTHON_PLUGIN} ${rbplan_protos}
    COMMAND protobuf::protoc -I${health_copy_dir} --python_out=${python_out}
            --grpc_python_out=${python_out}
            --plugin=protoc-gen-grpc_python=${RBPLAN_GRPC_PYTHON_PLUGIN}
            grpc_health/v1/health.proto
    DEPENDS ${python_inputs} ${RBPLAN_PROTO_DIR}/grpc/health/v1/health.proto
    WORKING_DIRECTORY ${RBPLAN_PROTO_DIR}
    COMMENT "protoc (Python) rbplan.v1 and grpc.health.v1"
    VERBATIM)
  add_custom_target(rbplan_python_stubs ALL DEPENDS ${python_outputs})
  # Where the examples and tests find the stubs (RBPLAN_PYTHON_STUBS).
  set(RBPLAN_PYTHON_STUBS_DIR ${python_out} CACHE INTERNAL "generated Python stubs")
else()
  message(WARNING "grpc_python_plugin not found: the Python client's stubs are not generated")
endif()
