# A project outside this repository's build that uses the installed ttc package to
# unit-test residual blocks of its own problem.
cmake_minimum_required(VERSION 3.16)
project(ttc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ttc 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE ttc::core)
