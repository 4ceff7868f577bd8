# rbplan_proto: the public contract (proto/rbplan/v1) as C++ messages and gRPC
# stubs, the server's stored-session format (proto/rbplan/store/v1), plus the
# vendored grpc.health.v1 stubs for clients and tests (Debian ships no
# health.proto; the server itself uses gRPC's built-in health service).
find_program(RBPLAN_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(RBPLAN_PROTO_FILES
    rbplan/v1/scenario.proto
    rbplan/v1/config.proto
    rbplan/v1/belief.proto
    rbplan/v1/session.proto
    rbplan/v1/plan.proto
    rbplan/v1/planning_service.proto
    rbplan/store/v1/session_snapshot.proto
    rbplan/auth/v1/tokens.proto
    grpc/health/v1/health.proto)
# Files that declare a service and so also get gRPC stubs.
set(RBPLAN_PROTO_SERVICES rbplan/v1/planning_service.proto grpc/health/v1/health.proto)

# Every file is regenerated when any .proto changes: imports make them depend
# on each other, and protoc is fast.
list(TRANSFORM RBPLAN_PROTO_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE all_proto_paths)

set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${generated_dir})
set(generated_sources)
foreach(proto ${RBPLAN_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(outputs ${generated_dir}/${stem}.pb.cc ${generated_dir}/${stem}.pb.h)
  set(grpc_args)
  if(proto IN_LIST RBPLAN_PROTO_SERVICES)
    list(APPEND outputs ${generated_dir}/${stem}.grpc.pb.cc ${generated_dir}/${stem}.grpc.pb.h)
    set(grpc_args --grpc_out=${generated_dir}
                  --plugin=protoc-gen-grpc=${RBPLAN_GRPC_CPP_PLUGIN})
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND protobuf::protoc --cpp_out=${generated_dir} ${grpc_args}
            -I${CMAKE_CURRENT_SOURCE_DIR} -I${Protobuf_INCLUDE_DIRS}
            ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${all_proto_paths}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "protoc ${proto}"
    VERBATIM)
  list(APPEND generated_sources ${outputs})
endforeach()

add_library(rbplan_proto STATIC ${generated_sources})
# Generated code is not ours to keep warning-free: no -Werror here, and the
# headers are SYSTEM includes so that our targets' warnings skip them.
target_include_directories(rbplan_proto SYSTEM PUBLIC $<BUILD_INTERFACE:${generated_dir}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rbplan>)
target_link_libraries(rbplan_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_features(rbplan_proto PUBLIC cxx_std_17)
# The .proto sources themselves, for tools that generate other languages.
set(RBPLAN_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "proto/ source folder")
# The generated headers, which cmake/RbplanInstall.cmake installs.
set(RBPLAN_PROTO_GENERATED_DIR ${generated_dir} CACHE INTERNAL "generated C++ messages and stubs")

# grpc.reflection.v1alpha, for rbplan's own reflection service and the tests'
# reflection client: apart from rbplan_proto, which is the installed contract
# (a user's program linking libgrpc++_reflection must not get these twice).
set(reflection_stem grpc/reflection/v1alpha/reflection)
set(reflection_sources
    ${generated_dir}/${reflection_stem}.pb.cc ${generated_dir}/${reflection_stem}.pb.h
    ${generated_dir}/${reflection_stem}.grpc.pb.cc ${generated_dir}/${reflection_stem}.grpc.pb.h)
add_custom_command(
  OUTPUT ${reflection_sources}
  COMMAND protobuf::protoc --cpp_out=${generated_dir} --grpc_out=${generated_dir}
          --plugin=protoc-gen-grpc=${RBPLAN_GRPC_CPP_PLUGIN}
          -I${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${reflection_stem}.proto
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${reflection_stem}.proto
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "protoc ${reflection_stem}.proto"
  VERBATIM)
add_library(rbplan_reflection_proto STATIC ${reflection_sources})
target_include_directories(rbplan_reflection_proto SYSTEM PUBLIC ${generated_dir})
target_link_libraries(rbplan_reflection_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_features(rbplan_reflection_proto PUBLIC cxx_std_17)
