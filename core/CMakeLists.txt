# rbplan_core: the RB-POMDP library (models, filters, quadrature, planners).
# No gRPC, no I/O: it depends on Eigen and abseil only (DESIGN §2).
file(GLOB RBPLAN_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/math/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/quadrature/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/filters/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/planners/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/agent/*.cc)
add_library(rbplan_core STATIC ${RBPLAN_CORE_SOURCES})
target_include_directories(rbplan_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_core PUBLIC Eigen3::Eigen absl::status absl::statusor
                      absl::strings absl::span absl::time absl::synchronization)
target_compile_features(rbplan_core PUBLIC cxx_std_17)
rbplan_set_warnings(rbplan_core)

# The flag-name spelling every rbplan program accepts (--max-sessions or
# --max_sessions). Plain std::string work with no dependency, so that the
# client programs, which do not link the RB-POMDP library, can share it.
add_library(rbplan_command_line STATIC ${CMAKE_CURRENT_SOURCE_DIR}/util/command_line.cc
            ${CMAKE_CURRENT_SOURCE_DIR}/util/heap_retention.cc)
target_include_directories(rbplan_command_line PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_command_line PUBLIC absl::flags_usage absl::strings)
target_compile_features(rbplan_command_line PUBLIC cxx_std_17)
rbplan_set_warnings(rbplan_command_line)
