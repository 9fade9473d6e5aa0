find_package(benchmark)
add_executable(aero_bench aero_bench.cc)
target_link_libraries(aero_bench PRIVATE ttc_hl20 benchmark::benchmark)

# The sparse back ends Ceres offers, called directly (Ceres' wrappers are internal):
# CHOLMOD and CXSparse from libsuitesparse-dev.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_path(CXSPARSE_INCLUDE_DIR cs.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(CXSPARSE_LIBRARY cxsparse)
foreach(v CHOLMOD_INCLUDE_DIR CXSPARSE_INCLUDE_DIR CHOLMOD_LIBRARY CXSPARSE_LIBRARY)
  if(NOT ${v})  # find_*(... REQUIRED) needs CMake 3.18
    message(FATAL_ERROR "sparsity_bench: ${v} not found (libsuitesparse-dev)")
  endif()
endforeach()
add_executable(sparsity_bench sparsity_bench.cc)
target_include_directories(sparsity_bench PRIVATE ${CHOLMOD_INCLUDE_DIR}
                                                  ${CXSPARSE_INCLUDE_DIR})
target_link_libraries(sparsity_bench PRIVATE ttc_hl20 benchmark::benchmark
                                             ${CHOLMOD_LIBRARY} ${CXSPARSE_LIBRARY})

add_executable(solve_bench solve_bench.cc)
target_link_libraries(solve_bench PRIVATE ttc_hl20)
# The race of issue 6: runs the ttc binary itself, so every number is what a user gets.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(race_bench race_bench.cc)
target_link_libraries(race_bench PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(race_bench PRIVATE TTC_BINARY="$<TARGET_FILE:ttc>"
                           TTC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(race_bench ttc)

# The race bench end to end on a tiny mesh: every solver runs and the table says what
# happened (ours feasible and bracketed; IPOPT's row present with its status).
if(TTC_BUILD_TESTS)
  add_test(NAME RaceBench.RunsEverySolverOnATinyMesh
           COMMAND race_bench --runs 1 --meshes 3/6 --ipopt-time-limit 5
                   --work ${CMAKE_CURRENT_BINARY_DIR}/race_smoke
                   --csv ${CMAKE_CURRENT_BINARY_DIR}/race_smoke.csv
                   --markdown ${CMAKE_CURRENT_BINARY_DIR}/race_smoke.md)
  set_tests_properties(RaceBench.RunsEverySolverOnATinyMesh PROPERTIES LABELS slow
    PASS_REGULAR_EXPRESSION "3/6 \\| ours \\|[^\n]*\\| 1 of 1 \\| bracketed \\|[^\n]*\n[^\n]*ipopt cold[^\n]*\n[^\n]*ipopt warm")
endif()
