find_package(benchmark)
add_executable(aero_bench aero_bench.cc)
target_link_libraries(aero_bench PRIVATE ttc_core benchmark::benchmark)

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
target_link_libraries(sparsity_bench PRIVATE ttc_core benchmark::benchmark
                                             ${CHOLMOD_LIBRARY} ${CXSPARSE_LIBRARY})

add_executable(solve_bench solve_bench.cc)
target_link_libraries(solve_bench PRIVATE ttc_core)
