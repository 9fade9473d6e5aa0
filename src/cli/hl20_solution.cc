#include "src/cli/hl20_solution.h"

#include <fstream>

#include "problems/hl20/hl20_problem_file.h"
#include "src/transcription/scheme.h"

namespace ttc::cli {

std::string DefaultProblemFile() {
#ifdef TTC_DEFAULT_PROBLEM_FILE
  if (std::ifstream(TTC_DEFAULT_PROBLEM_FILE).good()) return TTC_DEFAULT_PROBLEM_FILE;
#endif
  return "";
}

Hl20Solution LoadHl20Solution(const std::string& solution_file,
                              const std::string& problem_file) {
  Hl20Solution s;
  s.data = ReadSolutionFile(solution_file);
  const std::string file = problem_file.empty() ? DefaultProblemFile() : problem_file;
  if (file.empty()) {
    s.problem_source = "built-in defaults";
  } else {
    s.problem = hl20::ReadHl20ProblemFile(file).problem;
    s.problem_source = file;
  }
  // The vehicle model must be the one the solution was computed with.
  if (s.data.aero != s.problem.vehicle().AeroModelName()) {
    throw SolutionFileError("model.aero",
                            "\"" + s.data.aero + "\" differs from the problem's (\"" +
                                s.problem.vehicle().AeroModelName() + "\", " +
                                s.problem_source +
                                "); pass the problem file it was solved with");
  }
  if (s.data.rate_damping != s.problem.vehicle().rate_damping) {
    throw SolutionFileError("model.rate_damping",
                            "differs from the problem's (" + s.problem_source +
                                "); pass the problem file it was solved with");
  }
  try {
    s.layout = MakeLayout(s.problem.spec(), s.data.scheme());
  } catch (const std::invalid_argument& e) {
    throw SolutionFileError("scheme", e.what());
  }
  s.map = MakeCrossGridMap(*s.layout);
  LoadIntoLayout(s.data, s.problem.spec(), s.layout.get());
  return s;
}

}  // namespace ttc::cli
