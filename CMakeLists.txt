cmake_minimum_required(VERSION 3.20)
project(rbplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RBPLAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RBPLAN_TSAN "Build with ThreadSanitizer" OFF)
option(RBPLAN_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
option(RBPLAN_BUILD_TESTS "Build the GoogleTest suites in tests/" ON)
option(RBPLAN_FUZZ "Build the libFuzzer targets of fuzz/ (clang; scripts/fuzz.sh)" OFF)
if(RBPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RBPLAN_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Coverage for libFuzzer everywhere, ASan and UBSan to catch what a crash
  # would hide; the fuzz targets add -fsanitize=fuzzer (the main) themselves.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Install locations (lib/, include/, share/, ...) before any directory uses them.
include(GNUInstallDirs)
include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(absl REQUIRED)

add_subdirectory(core)
# Model plug-ins: loading them (dlopen), and the contract checker.
add_subdirectory(plugins)
# The world layer: the true world and the map family, on the core alone.
add_subdirectory(world)

# The service side needs gRPC and Protocol Buffers (Debian bookworm: protobuf
# has no CMake config, so FindProtobuf in module mode; gRPC ships one).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
foreach(part proto wire server client)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

if(RBPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# The fuzz targets and, in ordinary builds, their corpus replays (ctest).
add_subdirectory(fuzz)

if(RBPLAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Programs beside the library: the simulator and experiments, developer tools
# (the planner sweep), the container's health probe.
foreach(tool_dir sim tools docker)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${tool_dir}/CMakeLists.txt)
    add_subdirectory(${tool_dir})
  endif()
endforeach()

# Install rules, the exported CMake package and the .deb (docs/CLIENTS.md,
# README "Install"); after every directory, since they name their targets.
include(cmake/RbplanInstall.cmake)
include(cmake/RbplanPackaging.cmake)
