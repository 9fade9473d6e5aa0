// An HL-20 solution file loaded for `verify` and `plot`: the strictly read file, the
// problem it is checked against (a problem file, by default problems/hl20/hl20.json),
// and the layout and cross-grid map holding its values.
#ifndef TTC_SRC_CLI_HL20_SOLUTION_H_
#define TTC_SRC_CLI_HL20_SOLUTION_H_

#include <memory>
#include <string>

#include "problems/hl20/hl20_problem.h"
#include "src/io/solution_reader.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/variable_layout.h"

namespace ttc::cli {

struct Hl20Solution {
  SolutionData data;
  hl20::Hl20Problem problem;
  std::string problem_source;  // the problem file read, or "built-in defaults"
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
};

// The problem file used when none is given: the source tree's problems/hl20/hl20.json
// if it is there, else the built-in defaults (the same values).
std::string DefaultProblemFile();

// Throws SolutionFileError, hl20::ProblemFileError or std::runtime_error (all bad
// input) when the file cannot be read, is malformed, or does not fit the problem.
Hl20Solution LoadHl20Solution(const std::string& solution_file,
                              const std::string& problem_file);

}  // namespace ttc::cli

#endif  // TTC_SRC_CLI_HL20_SOLUTION_H_
