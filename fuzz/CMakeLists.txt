# libFuzzer targets (clang only: configure with CMAKE_CXX_COMPILER=clang++ and
# TTC_BUILD_FUZZERS=ON; .ci/run does, with TTC_SANITIZE=address,undefined). Build them
# with `--target fuzzers`, which builds only the readers and what they need, not the
# solver.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TTC_BUILD_FUZZERS needs clang (libFuzzer): "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()

# The readers and their dependencies, instrumented for coverage.
add_library(ttc_fuzz_readers STATIC
  ${PROJECT_SOURCE_DIR}/problems/hl20/hl20_problem_file.cc
  ${PROJECT_SOURCE_DIR}/src/transcription/scheme.cc
  ${PROJECT_SOURCE_DIR}/src/transcription/variable_layout.cc
  ${PROJECT_SOURCE_DIR}/src/transcription/grid.cc
  ${PROJECT_SOURCE_DIR}/src/transcription/collocation_weights.cc
  ${PROJECT_SOURCE_DIR}/src/transcription/cross_grid_map.cc
  ${PROJECT_SOURCE_DIR}/src/transcription/problem_size.cc
  ${PROJECT_SOURCE_DIR}/src/io/solution_reader.cc
  ${PROJECT_SOURCE_DIR}/src/io/json_fields.cc
)
target_include_directories(ttc_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ttc_fuzz_readers PUBLIC ttc_aero Ceres::ceres
                      nlohmann_json::nlohmann_json)
target_compile_options(ttc_fuzz_readers PUBLIC -fsanitize=fuzzer-no-link)

add_custom_target(fuzzers)

# ttc_add_fuzzer(NAME): fuzz/NAME.cc is one libFuzzer executable; its seed corpus is
# fuzz/corpus/<NAME without _fuzzer>/.
function(ttc_add_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ttc_fuzz_readers)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${name})
endfunction()

ttc_add_fuzzer(problem_file_fuzzer)
ttc_add_fuzzer(solution_file_fuzzer)
