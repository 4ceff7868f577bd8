# `cmake --install`: the libraries a robot stack links (rbplan::core,
# rbplan::client, rbplan::proto) with their public headers, an exported CMake
# package and a pkg-config file (component "development"); the programs, the
# .proto contract and the systemd unit with its flag file (component
# "server", which is also what the .deb carries: cmake/RbplanPackaging.cmake).
#
# Included from the top-level CMakeLists.txt after every directory, so that
# the install rules of targets defined anywhere live in this one file.
include(CMakePackageConfigHelpers)

set(RBPLAN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/rbplan)
# Installed headers keep their in-tree spelling ("core/...", "client/...",
# "rbplan/v1/...") under one folder of their own, so that /usr/include gets
# no folders as generic as core/ and client/.
set(RBPLAN_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/rbplan)

# --- libraries ----------------------------------------------------------------
set_target_properties(rbplan_core PROPERTIES EXPORT_NAME core)
set_target_properties(rbplan_client PROPERTIES EXPORT_NAME client)
set_target_properties(rbplan_proto PROPERTIES EXPORT_NAME proto)
set_target_properties(rbplan_model_plugin PROPERTIES EXPORT_NAME model_plugin)
install(TARGETS rbplan_core rbplan_client rbplan_proto rbplan_model_plugin
        EXPORT rbplanTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        INCLUDES DESTINATION ${RBPLAN_INSTALL_INCLUDEDIR})

# Public headers only: the core's, minus its internals (quadrature_internal.h,
# the programs' command-line helpers in util/); the client library's, minus
# the programs' TLS flags; the generated messages of the public contract
# (rbplan.v1) and of grpc.health.v1, not the server's stored-session and
# token formats. tests/install/check_installed_headers.py checks that every
# installed header's includes are installed too.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/ DESTINATION ${RBPLAN_INSTALL_INCLUDEDIR}/core
        COMPONENT development FILES_MATCHING PATTERN "*.h"
        PATTERN "quadrature_internal.h" EXCLUDE PATTERN "util" EXCLUDE)
install(FILES ${RBPLAN_GENERATED_INCLUDE_DIR}/core/version/version.h
        DESTINATION ${RBPLAN_INSTALL_INCLUDEDIR}/core/version COMPONENT development)
install(FILES ${PROJECT_SOURCE_DIR}/client/conversions.h
              ${PROJECT_SOURCE_DIR}/client/planning_client.h
              ${PROJECT_SOURCE_DIR}/client/rbplan_client.h
              ${PROJECT_SOURCE_DIR}/client/retry_policy.h
              ${PROJECT_SOURCE_DIR}/client/run_stream.h
              ${PROJECT_SOURCE_DIR}/client/session_config.h
              ${PROJECT_SOURCE_DIR}/client/tls_credentials.h
        DESTINATION ${RBPLAN_INSTALL_INCLUDEDIR}/client COMPONENT development)
install(DIRECTORY ${RBPLAN_PROTO_GENERATED_DIR}/rbplan/v1
        DESTINATION ${RBPLAN_INSTALL_INCLUDEDIR}/rbplan COMPONENT development
        FILES_MATCHING PATTERN "*.pb.h")
install(DIRECTORY ${RBPLAN_PROTO_GENERATED_DIR}/grpc/health/v1
        DESTINATION ${RBPLAN_INSTALL_INCLUDEDIR}/grpc/health COMPONENT development
        FILES_MATCHING PATTERN "*.pb.h")

install(EXPORT rbplanTargets NAMESPACE rbplan:: DESTINATION ${RBPLAN_INSTALL_CMAKEDIR}
        COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rbplanConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/rbplanConfig.cmake
                              INSTALL_DESTINATION ${RBPLAN_INSTALL_CMAKEDIR})
# 0.x: minor versions may break (semantic versioning before 1.0).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rbplanConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rbplanConfig.cmake
              ${PROJECT_BINARY_DIR}/rbplanConfigVersion.cmake
        DESTINATION ${RBPLAN_INSTALL_CMAKEDIR} COMPONENT development)

# pkg-config: one file for the three libraries. Its Requires are the .pc
# files Debian ships for gRPC, protobuf, Eigen and abseil, so that static
# linking pulls in their whole closure.
file(RELATIVE_PATH RBPLAN_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${PROJECT_SOURCE_DIR}/cmake/rbplan.pc.in ${PROJECT_BINARY_DIR}/rbplan.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/rbplan.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
        COMPONENT development)

# --- programs, contract, service ------------------------------------------------
set(RBPLAN_INSTALLED_PROGRAMS rbplan-server rbplan rbplan-sim rbplan-load rbplan-experiments
    rbplan-model-check)
install(TARGETS ${RBPLAN_INSTALLED_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT server)
# The .proto files of the public contract, for clients in other languages
# (protoc -I <prefix>/share/rbplan/proto).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/rbplan/v1
        DESTINATION ${CMAKE_INSTALL_DATADIR}/rbplan/proto/rbplan COMPONENT server
        FILES_MATCHING PATTERN "*.proto")
install(FILES ${PROJECT_SOURCE_DIR}/proto/grpc/health/v1/health.proto
        DESTINATION ${CMAKE_INSTALL_DATADIR}/rbplan/proto/grpc/health/v1 COMPONENT server)
install(FILES ${PROJECT_SOURCE_DIR}/CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
        COMPONENT server)

# The systemd unit and the server's flag file. Their paths depend on the
# prefix the install runs with (/usr for the .deb, anything for a plain
# `cmake --install --prefix`), which is known only at install time: the
# files are configured then. Prefix /usr puts the flag file in /etc, as
# GNUInstallDirs does; any other prefix in <prefix>/etc.
install(CODE "
  set(rbplan_prefix \"\${CMAKE_INSTALL_PREFIX}\")
  if(rbplan_prefix STREQUAL \"/usr\")
    set(RBPLAN_SYSCONFDIR /etc)
  else()
    set(RBPLAN_SYSCONFDIR \"\${rbplan_prefix}/etc\")
  endif()
  set(RBPLAN_BINDIR \"\${rbplan_prefix}/${CMAKE_INSTALL_BINDIR}\")
  set(unit \"\$ENV{DESTDIR}\${rbplan_prefix}/lib/systemd/system/rbplan-server.service\")
  set(flags \"\$ENV{DESTDIR}\${RBPLAN_SYSCONFDIR}/rbplan/rbplan-server.flags\")
  configure_file(\"${PROJECT_SOURCE_DIR}/packaging/systemd/rbplan-server.service.in\" \"\${unit}\" @ONLY)
  message(STATUS \"Installing: \${unit}\")
  if(EXISTS \"\${flags}\")
    # An administrator's edits survive a reinstall (the .deb: a conffile).
    message(STATUS \"Up-to-date (kept): \${flags}\")
  else()
    configure_file(\"${PROJECT_SOURCE_DIR}/packaging/systemd/rbplan-server.flags\" \"\${flags}\" COPYONLY)
    message(STATUS \"Installing: \${flags}\")
  endif()
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES \"\${unit}\" \"\${flags}\")
" COMPONENT server)
