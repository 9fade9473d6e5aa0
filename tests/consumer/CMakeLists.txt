# A project outside this repository's build that uses the installed ttc package: it
# unit-tests residual blocks of its own problem (consumer), and solves a problem of its
# own and checks the answer (lagged_brachistochrone, the example of docs/library.md).
cmake_minimum_required(VERSION 3.16)
project(ttc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ttc 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE ttc::core)
add_executable(lagged_brachistochrone lagged_brachistochrone.cc)
target_link_libraries(lagged_brachistochrone PRIVATE ttc::core)
