# Loading model plug-ins (docs/MODELS.md): the directory and file checks,
# dlopen, the entry point. Beside the core, not in it: this is I/O.
add_library(rbplan_plugins STATIC model_plugin_library.cc)
target_include_directories(rbplan_plugins PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbplan_plugins PUBLIC rbplan_core absl::status absl::statusor absl::strings
                      absl::str_format PRIVATE ${CMAKE_DL_LIBS})
rbplan_set_warnings(rbplan_plugins)

# rbplan-model-check: a plug-in's contract, checked before it is loaded.
add_executable(rbplan-model-check model_check_main.cc)
target_link_libraries(rbplan-model-check PRIVATE rbplan_plugins rbplan_command_line absl::flags
                      absl::flags_parse absl::flags_usage)
rbplan_set_warnings(rbplan-model-check)
