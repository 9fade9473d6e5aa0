// One HL-20 solve as `ttc solve` and the solve bench run it: the HL-20's guess and
// boundary conditions handed to the generic staged solve (src/solve/staged_solve.h).
#ifndef TTC_PROBLEMS_HL20_HL20_SOLVE_H_
#define TTC_PROBLEMS_HL20_HL20_SOLVE_H_

#include <functional>
#include <memory>
#include <string>

#include "problems/hl20/hl20_problem_file.h"
#include "src/io/solution_reader.h"
#include "src/solve/homotopy.h"
#include "src/solve/ipopt_solver.h"
#include "src/solve/staged_solve.h"
#include "src/transcription/variable_layout.h"

namespace ttc::hl20 {

using Hl20Solution = StagedSolution;

// Where a solve starts: the documented guess (setup.guess), or the point of a solution
// file, whose scheme must be setup.scheme (std::invalid_argument otherwise).
struct Hl20Start {
  const SolutionData* warm_start = nullptr;
  std::string warm_start_name;  // for messages: the file
};

// The problem, its guess and the scheme to solve, for the generic strategies.
StagedProblem<Hl20Problem> MakeStagedProblem(const Hl20Setup& setup);

// The layout a solve starts from; throws std::invalid_argument (scheme mismatch) or
// SolutionFileError (a file that does not fit the problem) before anything is solved.
std::unique_ptr<VariableLayout> MakeStartLayout(const Hl20Setup& setup,
                                                const Hl20Start& start);

// `settings` as given, with the file's bracket and first step; from the guess with the
// staged strategies of SolveStaged (mesh continuation, scheme transfer). With
// setup.refine_mesh, refined until the local error is within setup.mesh.tolerance
// (SolveRefined), and `mesh` (if given) receives how that went.
Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress,
                       const Hl20Start& start = {}, MeshOutcome* mesh = nullptr,
                       const std::function<void(const MeshPass&)>& pass_done = {});

// The same NLP solved by IPOPT from the same start (SolveStagedWithIpopt).
Hl20Solution SolveHl20WithIpopt(const Hl20Setup& setup, const IpoptSettings& settings,
                                const Hl20Start& start = {},
                                IpoptOutcome* outcome = nullptr);

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_SOLVE_H_
