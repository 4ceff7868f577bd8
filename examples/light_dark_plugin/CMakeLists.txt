# The light-dark model plug-in, built against an installed rbplan:
#
#   cmake -S examples/light_dark_plugin -B build-light-dark \
#         -DCMAKE_PREFIX_PATH=/usr/local      # where rbplan is installed
#   cmake --build build-light-dark
#   rbplan-model-check build-light-dark/liblight_dark.so
#   rbplan-server --model-plugin-dir=build-light-dark
#
# A copy of this folder is the template of a new model (docs/MODELS.md).
cmake_minimum_required(VERSION 3.20)
project(light_dark_plugin LANGUAGES CXX)

find_package(rbplan 0.1 CONFIG REQUIRED)

# MODULE: a library loaded at run time (dlopen), never linked against.
add_library(light_dark MODULE light_dark.cc)
# rbplan::model_plugin is the plug-in interface alone (headers and Eigen):
# a plug-in links nothing of rbplan's, so the server's copy of the core is
# the only one in the process.
target_link_libraries(light_dark PRIVATE rbplan::model_plugin)
set_target_properties(light_dark PROPERTIES CXX_VISIBILITY_PRESET hidden
                                            VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(light_dark PRIVATE -Wall -Wextra -Wpedantic -Werror)
