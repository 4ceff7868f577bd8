# CPack: `cpack -G DEB` in the build tree makes rbplan_<version>_<arch>.deb,
# the server and tools (component "server" of cmake/RbplanInstall.cmake): the
# six programs in /usr/bin, the .proto contract in /usr/share/rbplan/proto,
# a systemd unit that runs rbplan-server as the unprivileged user rbplan with
# its flags from /etc/rbplan/rbplan-server.flags (a conffile). The libraries
# and headers are for a `cmake --install` prefix, not in the .deb: static
# libraries pin their users to this build's gRPC and abseil, which Debian
# would rather see as source. tests/package/deb_test.sh installs, starts and
# purges the package in a container.
set(CPACK_PACKAGE_NAME rbplan)
set(CPACK_PACKAGE_VENDOR "rbplan")
set(CPACK_PACKAGE_CONTACT "rbplan maintainers <rbplan@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "planning service for robots that cannot see their own state (RB-POMCPOW over gRPC)")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL server)
# One package, named rbplan rather than rbplan-server (the component's name).
set(CPACK_DEBIAN_SERVER_PACKAGE_NAME rbplan)
set(CPACK_DEBIAN_SERVER_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "rbplan keeps a Rao-Blackwellized particle-filter belief per session and picks
 the next action with the RB-POMCPOW planner under a time budget. This package
 carries rbplan-server (a systemd service), the rbplan CLI, rbplan-sim,
 rbplan-load, rbplan-experiments, rbplan-model-check (a model plug-in's
 contract checker) and the rbplan.v1 .proto files.")
# Depends from the shared libraries the programs link (dpkg-shlibdeps), plus
# what the maintainer scripts run (useradd, getent).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "passwd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/deb/conffiles
    ${PROJECT_SOURCE_DIR}/packaging/deb/postinst
    ${PROJECT_SOURCE_DIR}/packaging/deb/prerm
    ${PROJECT_SOURCE_DIR}/packaging/deb/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/packages)
include(CPack)
