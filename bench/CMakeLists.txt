find_package(benchmark REQUIRED)
add_executable(aero_bench aero_bench.cc)
target_link_libraries(aero_bench PRIVATE ttc_core benchmark::benchmark)
