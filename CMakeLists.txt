cmake_minimum_required(VERSION 3.16)
project(ttc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# TTC_REFERENCE_BLAS (below): Ceres' FindSuiteSparse links the BLAS that CMake's FindBLAS
# picks, ATLAS's libf77blas when it is installed, and a direct NEEDED libf77blas.so.3
# comes before libblas.so.3 in the load order, so the rpath alone left CHOLMOD's, SPQR's
# and MUMPS's BLAS calls on ATLAS (LD_DEBUG=bindings, docs/determinism.md). The generic
# vendor is libblas.so.3, which the rpath then resolves to the reference library.
option(TTC_REFERENCE_BLAS "Run on Debian's reference BLAS and LAPACK (libblas3, liblapack3)" OFF)
if(TTC_REFERENCE_BLAS)
  set(BLA_VENDOR Generic)
endif()
find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost REQUIRED)  # header-only Boost.Odeint, for `verify`'s propagation
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)  # coinor-libipopt-dev

option(TTC_BUILD_TESTS "Build the unit tests" ON)
option(TTC_BUILD_BENCH "Build the benchmarks" ON)
option(TTC_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

# TTC_SANITIZE=address,undefined builds everything of this project (not Ceres, glog or
# the other libraries, which stay uninstrumented) with those sanitizers, stopping at
# the first report so that a test or CI run fails on it.
set(TTC_SANITIZE "" CACHE STRING "Sanitizers for -fsanitize=, e.g. address,undefined")
if(TTC_SANITIZE)
  add_compile_options(-fsanitize=${TTC_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${TTC_SANITIZE})
  # Under AddressSanitizer Eigen stops trusting glibc's 16-byte malloc alignment and
  # stores a header before each block; libceres, built without it, frees and allocates
  # headerless blocks. Matrices crossing that boundary (GradientChecker's results) were
  # then freed 8 bytes early: heap-buffer-overflow in handmade_aligned_free. Keep the
  # uninstrumented libraries' choice, which is right for glibc on x86-64.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# The BLAS and LAPACK under SuiteSparse and MUMPS: Debian's alternatives pick ATLAS when
# it is installed, and its kernels' summation order follows the arrays' alignment, so one
# input gave different trajectories across builds and output paths (docs/determinism.md).
# With TTC_REFERENCE_BLAS every executable here looks in the reference implementations'
# folders first: DT_RPATH (--disable-new-dtags), which, unlike RUNPATH, also holds for the
# libraries it loads. Off by default: on it, MUMPS's numerics move IPOPT's bang-bang
# control 1.04e-6 off its bound in the sanitizer build, past a test's 1e-6, and the suite
# has not been re-checked on it (docs/determinism.md).
if(TTC_REFERENCE_BLAS)
  set(TTC_BLAS_DIRS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/blas
                    /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/lapack)
  foreach(dir IN LISTS TTC_BLAS_DIRS)
    if(NOT EXISTS ${dir})
      message(FATAL_ERROR "TTC_REFERENCE_BLAS: ${dir} is missing (install libblas3 and "
                          "liblapack3, or configure with -DTTC_REFERENCE_BLAS=OFF)")
    endif()
  endforeach()
  string(REPLACE ";" ":" ttc_blas_rpath "${TTC_BLAS_DIRS}")
  add_link_options("LINKER:--disable-new-dtags" "LINKER:-rpath,${ttc_blas_rpath}")
endif()

# aero/: TM-4302 model and atmosphere, header-only templates with no Ceres dependency.
add_library(ttc_aero INTERFACE)
target_include_directories(ttc_aero INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/ttc>)
target_link_libraries(ttc_aero INTERFACE Eigen3::Eigen)

# src/: the library. It knows no particular vehicle: the transcription, the solvers,
# file I/O, checks and plots (src/cli/ is the command line, built below).
add_library(ttc_core STATIC
  src/transcription/collocation_weights.cc
  src/transcription/grid.cc
  src/transcription/problem_size.cc
  src/transcription/variable_layout.cc
  src/transcription/cross_grid_map.cc
  src/transcription/transcription.cc
  src/transcription/block_prefetch.cc
  src/transcription/local_derivative_cache.cc
  src/transcription/scheme.cc
  src/transcription/mesh_bisection.cc
  src/check/jacobian_structure.cc
  src/check/normal_equations.cc
  src/check/multipliers.cc
  src/check/second_order.cc
  src/check/smoothness.cc
  src/check/stiffness.cc
  src/check/verify.cc
  src/io/atomic_file.cc
  src/io/solution_file.cc
  src/io/solution_reader.cc
  src/io/json_fields.cc
  src/batch/scenario_file.cc
  src/batch/batch_index.cc
  src/solve/interrupt.cc
  src/solve/solver_options.cc
  src/solve/suitesparse_memory.cc
  src/solve/feasibility.cc
  src/solve/smoothing_step.cc
  src/solve/sqp_step.cc
  src/solve/ipopt_solver.cc
  src/plot/plot.cc
  src/plot/batch_plot.cc
)
target_include_directories(ttc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(ttc_core PUBLIC ttc_aero Ceres::ceres nlohmann_json::nlohmann_json
                      Boost::headers PRIVATE PkgConfig::IPOPT)
# SuiteSparseQR for the multiplier estimates (src/check/multipliers.cc); the targets come
# with Ceres' own find_dependency(SuiteSparse).
target_link_libraries(ttc_core PRIVATE SuiteSparse::SPQR SuiteSparse::CHOLMOD ${CMAKE_DL_LIBS})

# problems/hl20: the HL-20 vehicle, its attitude conventions and 6DOF equations, its
# trim, guess and problem file, on top of the library.
add_library(ttc_hl20 STATIC
  problems/hl20/trim.cc
  problems/hl20/hl20_problem_file.cc
  problems/hl20/hl20_guess.cc
  problems/hl20/hl20_solve.cc
)
target_link_libraries(ttc_hl20 PUBLIC ttc_core ttc_aero)

set_target_properties(ttc_aero PROPERTIES EXPORT_NAME aero)
set_target_properties(ttc_hl20 PROPERTIES EXPORT_NAME hl20)
set_target_properties(ttc_core PROPERTIES EXPORT_NAME core)
target_include_directories(ttc_core PUBLIC $<INSTALL_INTERFACE:include/ttc>)
target_include_directories(ttc_hl20 PUBLIC $<INSTALL_INTERFACE:include/ttc>)

add_executable(ttc
  src/cli/main.cc
  src/cli/aero_command.cc
  src/cli/trim_command.cc
  src/cli/size_command.cc
  src/cli/solve_command.cc
  src/cli/hl20_solution.cc
  src/cli/verify_command.cc
  src/cli/plot_command.cc
  src/cli/batch_command.cc
  src/cli/batch_slurm.cc
)
target_link_libraries(ttc PRIVATE ttc_hl20 CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(ttc PRIVATE
  TTC_DEFAULT_PROBLEM_FILE="${PROJECT_SOURCE_DIR}/problems/hl20/hl20.json")

# Installation: the libraries, their headers (same relative paths as in the source tree,
# under include/ttc) and a package config, so that `find_package(ttc)` works.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS ttc_aero ttc_hl20 ttc_core EXPORT ttcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION include/ttc)
install(TARGETS ttc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir aero residuals src problems)
  install(DIRECTORY ${dir}/ DESTINATION include/ttc/${dir} FILES_MATCHING PATTERN "*.h")
endforeach()
install(EXPORT ttcTargets NAMESPACE ttc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ttc)
configure_package_config_file(cmake/ttcConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ttcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ttc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ttcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ttcConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ttcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ttc)

if(TTC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TTC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TTC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
