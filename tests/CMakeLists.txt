find_package(GTest REQUIRED)
find_package(Boost REQUIRED)  # header-only odeint, for independent propagation in tests
include(GoogleTest)

set(TTC_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# ttc_add_test(NAME [LIBS ...] [SLOW FILTER] [PROPERTIES ...]): tests/NAME.cc is one
# GoogleTest executable; every TEST in it becomes its own ctest entry, with the ctest
# PROPERTIES. Those matching the gtest filter SLOW (the long end-to-end solves, and what
# needs their output: 10x slower under the sanitizers) get the label "slow", which CI's
# sanitizer build leaves out (ctest -LE slow) to stay within CI's time.
function(ttc_add_test name)
  cmake_parse_arguments(ARG "" "SLOW" "LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ttc_hl20 GTest::gtest GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE TTC_TEST_DATA_DIR="${TTC_TEST_DATA_DIR}")
  set(properties)
  if(ARG_PROPERTIES)
    set(properties PROPERTIES ${ARG_PROPERTIES})
  endif()
  if(ARG_SLOW)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_SLOW}"
                         PROPERTIES LABELS slow ${ARG_PROPERTIES})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_SLOW}"
                         ${properties})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${properties})
  endif()
endfunction()

# Definitions for tests that run the ttc binary.
function(ttc_binary_test_definitions name)
  target_compile_definitions(${name} PRIVATE TTC_BINARY="$<TARGET_FILE:ttc>"
                             TTC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             TTC_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endfunction()

ttc_add_test(atmosphere_test)
ttc_add_test(natural_cubic_spline_test)
ttc_add_test(tm4302_test)
ttc_add_test(attitude_test)
ttc_add_test(dynamics_test LIBS Boost::headers)
ttc_add_test(trim_test)
ttc_add_test(collocation_weights_test)
ttc_add_test(grid_test)
ttc_add_test(problem_size_test)
ttc_add_test(variable_layout_test)
ttc_add_test(transcription_test)
ttc_add_test(normal_equations_test)
ttc_add_test(cross_grid_map_test)
ttc_add_test(scheme_transfer_test)
ttc_add_test(collocation_residuals_test)
ttc_add_test(block_prefetch_test)
ttc_add_test(local_derivative_cache_test)
ttc_add_test(trajectory_evaluator_test)
ttc_add_test(hl20_point_mass_test)
ttc_add_test(hl20_guess_test)
target_compile_definitions(hl20_guess_test PRIVATE TTC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ttc_add_test(hl20_solve_test SLOW "Hl20Family*:Hl20ModelContinuation*")
target_compile_definitions(hl20_solve_test PRIVATE TTC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ttc_add_test(hl20_problem_file_test)
target_compile_definitions(hl20_problem_file_test PRIVATE
                           TTC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ttc_add_test(interrupt_test)
ttc_add_test(cli_test)
target_compile_definitions(cli_test PRIVATE TTC_BINARY="$<TARGET_FILE:ttc>"
                           TTC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The 6/24 solve writes solve_6_24/solution.json, which the verify and plot command
# tests read (a ctest fixture, so the ~40 s solve runs once).
ttc_add_test(solve_test SLOW
             "Solve.ReducedMesh*:Solve.TwoRuns*:Solve.WarmStart*:Solve.TurnTo45Deg*:Solve.MeshRefinement*:Solve.RefinementSplits*"
             PROPERTIES FIXTURES_SETUP hl20_solution_6_24)
ttc_binary_test_definitions(solve_test)
ttc_add_test(solution_reader_test)
ttc_add_test(solution_file_test)
ttc_add_test(ipopt_solver_test)
ttc_add_test(multipliers_test)
ttc_add_test(mesh_resample_test)
ttc_add_test(mesh_bisection_test)
ttc_add_test(mesh_refinement_test)
ttc_add_test(feasibility_test)
ttc_add_test(solver_options_test)
ttc_add_test(suitesparse_memory_test LIBS SuiteSparse::SPQR SuiteSparse::CHOLMOD)
ttc_add_test(homotopy_test)
ttc_add_test(tangent_step_test)
ttc_add_test(second_order_test)
ttc_add_test(sqp_step_test)
ttc_add_test(infeasibility_test)
ttc_add_test(staged_solve_test)
ttc_add_test(smoothness_test)
ttc_add_test(stiffness_test)
ttc_add_test(verify_test)
ttc_add_test(plot_test)
ttc_add_test(batch_plot_test)
ttc_add_test(verify_command_test SLOW "*" PROPERTIES FIXTURES_REQUIRED hl20_solution_6_24)
ttc_binary_test_definitions(verify_command_test)
ttc_add_test(plot_command_test SLOW "*" PROPERTIES FIXTURES_REQUIRED hl20_solution_6_24)
ttc_binary_test_definitions(plot_command_test)

# Matrix Market export read back by SciPy (installed by scripts/install-deps.sh).
add_test(NAME MatrixMarket.ReadBySciPy
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mtx_roundtrip.sh $<TARGET_FILE:ttc>
                 ${CMAKE_CURRENT_BINARY_DIR})

# The library consumed from outside: install, find_package(ttc), build, run. Not in a
# sanitizer build: the consumer would need the sanitizer flags too.
if(NOT TTC_SANITIZE)
  add_test(NAME Install.ConsumerProject
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Install.ConsumerProject PROPERTIES TIMEOUT 600)
endif()

# ttc batch: the scenario file (library), and batches of small solves through the binary.
ttc_add_test(scenario_file_test)
ttc_binary_test_definitions(scenario_file_test)
ttc_add_test(batch_index_test)
target_compile_definitions(batch_index_test PRIVATE
                           TTC_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
ttc_add_test(batch_test SLOW "BatchRun*")
ttc_binary_test_definitions(batch_test)
# Through a real Slurm cluster (scripts/slurm-local.sh start first): label slurm, which
# runs only where that cluster is up (ctest -L slurm).
ttc_add_test(batch_slurm_test PROPERTIES LABELS slurm)
ttc_binary_test_definitions(batch_slurm_test)

# A refined HL-20 solution (57/245 unequal segments, local error <= 1e-4 everywhere,
# docs/mesh-refinement.md): `ttc verify` passes every check it gates on.
add_test(NAME Verify.RefinedHl20SolutionPassesEveryCheck
         COMMAND $<TARGET_FILE:ttc> verify ${CMAKE_CURRENT_SOURCE_DIR}/data/hl20_refined/solution.json
                 --problem ${PROJECT_SOURCE_DIR}/problems/hl20/hl20.json)
# The longest test outside the label slow (38 s in Release, 48 s under the sanitizers,
# docs/ci.md): a high COST starts it first under ctest -j2 in a fresh build, which has no
# CTestCostData.txt yet; declared last, it would otherwise start last and run alone.
set_tests_properties(Verify.RefinedHl20SolutionPassesEveryCheck PROPERTIES COST 1000)
