# rbplan_core: the RB-POMDP library (models, filters, quadrature, planners).
# No gRPC, no I/O: it depends on Eigen and abseil only (docs/ARCHITECTURE.md,
# Layers).
file(GLOB RBPLAN_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/math/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/quadrature/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/models/*/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/filters/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/planners/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/agent/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/plugin/*.cc)
add_library(rbplan_core STATIC ${RBPLAN_CORE_SOURCES})
# The model's batched likelihood loops over particles with sqrt and selects
# in them: without errno (which nothing reads) GCC can vectorize sqrt, and
# without trapping math it may compute both sides of a select (if-convert),
# which the vectorizer needs. Neither changes a result: they concern errno
# and floating-point exception flags only.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/models/localization/localization_model.cc
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

# The project version as a header (core/version/version.h), generated into the
# build tree so that project(VERSION) stays its only source.
set(RBPLAN_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/generated CACHE INTERNAL "generated headers")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version/version.h.in
               ${RBPLAN_GENERATED_INCLUDE_DIR}/core/version/version.h @ONLY)

# Headers are included as "core/...": from the source and build trees here,
# from <prefix>/include/rbplan once installed (cmake/RbplanInstall.cmake).
target_include_directories(rbplan_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<BUILD_INTERFACE:${RBPLAN_GENERATED_INCLUDE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rbplan>)
target_link_libraries(rbplan_core PUBLIC Eigen3::Eigen absl::status absl::statusor
                      absl::strings absl::span absl::time absl::synchronization)
target_compile_features(rbplan_core PUBLIC cxx_std_17)
# Same seed, same belief on every machine (docs/ARCHITECTURE.md, Invariants): no fused
# multiply-add contraction, which GCC does by default in C++ wherever the
# target has FMA (-march=native, the AVX2 clones of localization_model.cc)
# and which rounds differently. Public: the filters and planners are
# templates compiled in their users.
target_compile_options(rbplan_core PUBLIC -ffp-contract=off)
rbplan_set_warnings(rbplan_core)

# What a model plug-in compiles against (docs/MODELS.md): the C ABI and the
# C++ helper of core/plugin/, header-only, with Eigen. A plug-in links none
# of rbplan's libraries: the server's core is the one in the process.
add_library(rbplan_model_plugin INTERFACE)
target_include_directories(rbplan_model_plugin INTERFACE
                           $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rbplan>)
target_link_libraries(rbplan_model_plugin INTERFACE Eigen3::Eigen)
target_compile_features(rbplan_model_plugin INTERFACE cxx_std_17)

# The flag-name spelling every rbplan program accepts (--max-sessions or
# --max_sessions). Plain std::string work with no dependency, so that the
# client programs, which do not link the RB-POMDP library, can share it.
add_library(rbplan_command_line STATIC ${CMAKE_CURRENT_SOURCE_DIR}/util/command_line.cc
            ${CMAKE_CURRENT_SOURCE_DIR}/util/heap_retention.cc)
target_include_directories(rbplan_command_line PUBLIC ${PROJECT_SOURCE_DIR} ${RBPLAN_GENERATED_INCLUDE_DIR})
target_link_libraries(rbplan_command_line PUBLIC absl::flags_usage absl::strings)
target_compile_features(rbplan_command_line PUBLIC cxx_std_17)
rbplan_set_warnings(rbplan_command_line)
