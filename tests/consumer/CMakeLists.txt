# A project outside rbplan's tree, as a user's robot stack would be: it finds
# an installed rbplan (cmake --install ... --prefix P; configure with
# -DCMAKE_PREFIX_PATH=P, or nothing for /usr and /usr/local) and links the
# client and the core. tests/install/consumer_test.py builds and runs it.
cmake_minimum_required(VERSION 3.20)
project(rbplan_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(rbplan CONFIG REQUIRED)

add_executable(rbplan_consumer main.cc)
target_link_libraries(rbplan_consumer PRIVATE rbplan::client rbplan::core)
