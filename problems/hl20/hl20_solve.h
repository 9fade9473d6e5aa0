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

// The problem, its guess and the scheme to solve, for the generic strategies. Its
// neighbour (boundary-condition continuation, when no guess gives a feasible first
// stage) is the paper's case: the same setup with the paper's boundary values (those of
// Hl20Problem's own spec) for the states the paper fixes, solved from the same guesses;
// none when the setup has the paper's values already or those are outside its bounds.
StagedProblem<Hl20Problem> MakeStagedProblem(const Hl20Setup& setup);

// The layout a solve starts from; throws std::invalid_argument (scheme mismatch) or
// SolutionFileError (a file that does not fit the problem) before anything is solved.
// A warm start holds the problem file's boundary values, or with
// `keep_file_boundary_values` the solution file's own (SolveHl20 then moves them to the
// problem's by boundary-condition continuation).
std::unique_ptr<VariableLayout> MakeStartLayout(const Hl20Setup& setup,
                                                const Hl20Start& start,
                                                bool keep_file_boundary_values = false);

// A value of an HL-20 quantity (a state, control, path or terminal constraint of
// Hl20Problem's spec, or T) as people read it: angles in degrees ("180 deg"), body
// rates and d(gamma)/dt in deg/s, h in km from 1 km up and in m below, V and the sink
// rate in m/s, T in s; anything else as the number. For the infeasibility diagnosis
// (InfeasibilitySettings::format_value).
std::string FormatHl20Value(const std::string& quantity, double value);

// `settings` as given, with the file's bracket and first step and the diagnosis in
// physical units (FormatHl20Value); from the guess with the staged strategies of
// SolveStaged (mesh continuation, the track guess, boundary-condition continuation from
// the paper's case, scheme transfer); from a warm start at other boundary values than
// the problem file's with boundary-condition continuation from the warm start's. With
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
