// One HL-20 solve as `ttc solve` and the solve bench run it: the layout for the scheme,
// the documented guess, the boundary conditions, then RunHomotopy.
#ifndef TTC_PROBLEMS_HL20_HL20_SOLVE_H_
#define TTC_PROBLEMS_HL20_HL20_SOLVE_H_

#include <functional>
#include <memory>

#include "problems/hl20/hl20_problem_file.h"
#include "src/cross_grid_map.h"
#include "src/homotopy.h"
#include "src/ipopt_solver.h"
#include "src/solution_reader.h"
#include "src/variable_layout.h"

namespace ttc::hl20 {

struct Hl20Solution {
  std::unique_ptr<VariableLayout> layout;  // the returned point
  std::unique_ptr<CrossGridMap> map;
  HomotopyResult result;
};

// Where a solve starts: the documented guess (setup.guess), or the point of a solution
// file, whose scheme must be setup.scheme (std::invalid_argument otherwise).
struct Hl20Start {
  const SolutionData* warm_start = nullptr;
  std::string warm_start_name;  // for messages: the file
};

// The layout a solve starts from; throws std::invalid_argument (scheme mismatch) or
// SolutionFileError (a file that does not fit the problem) before anything is solved.
std::unique_ptr<VariableLayout> MakeStartLayout(const Hl20Setup& setup,
                                                const Hl20Start& start);

// `settings` as given, with the file's bracket and first step. From the guess, a
// multi-rate scheme with more than 24 coarse segments is first solved with half the
// segments in every group (recursively) and started from that solution, resampled
// (mesh continuation; the result's iterations and message include it). A standard scheme
// whose segment count divides by 4 gets a fallback start when it starts from the guess:
// if its first stage stalls, the two-timescale n/4 x 4 first stage (same fine grid) is
// solved from the guess and carried over (src/scheme_transfer.h).
Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress,
                       const Hl20Start& start = {});

// The same NLP solved by IPOPT (src/ipopt_solver.h) from the same start. The result is
// reported as a one-step homotopy (stage "ipopt"): converged means IPOPT's status is
// Solve_Succeeded or Solved_To_Acceptable_Level, feasible is checked at the returned
// point with the homotopy's acceptance test (CheckFeasibility, same tolerances).
Hl20Solution SolveHl20WithIpopt(const Hl20Setup& setup, const IpoptSettings& settings,
                                const Hl20Start& start = {},
                                IpoptOutcome* outcome = nullptr);

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_SOLVE_H_
