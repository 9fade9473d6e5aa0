// Solve strategies that work for any problem (solve-strategy.md): a solve from the
// problem's guess on a fine multi-rate mesh first solves the half mesh (recursively) and
// starts from it (mesh continuation); a standard (single-grid) scheme whose first stage
// stalls from the guess is started from the two-timescale first stage on the same fine
// grid (scheme transfer). The problem supplies its guess on any mesh; the rest is here.
// IPOPT on the same NLP is here too, with the homotopy's own acceptance test.
#ifndef TTC_SRC_SOLVE_STAGED_SOLVE_H_
#define TTC_SRC_SOLVE_STAGED_SOLVE_H_

#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "src/check/multipliers.h"
#include "src/solve/homotopy.h"
#include "src/solve/ipopt_solver.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/mesh_resample.h"
#include "src/transcription/scheme.h"
#include "src/transcription/scheme_transfer.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

// Fills a layout of any scheme of the problem with the problem's initial guess.
using GuessFiller = std::function<void(VariableLayout*)>;

// Another guess of the problem, tried when the first stage stalls from `guess`.
struct AlternativeGuess {
  std::string name;  // for the progress table and messages: "track guess"
  GuessFiller fill;
};

// A problem together with its guess and the scheme to solve.
template <typename Problem>
struct StagedProblem {
  const Problem& problem;
  GuessFiller guess;
  Scheme scheme;
  // Tried in order, each with its own first stage (named "<name> feasibility" in the
  // progress table), when the first stage from `guess` stalls; the first feasible one is
  // the start of the "seeded" stage, then the homotopy. Before the scheme transfer.
  std::vector<AlternativeGuess> alternatives = {};
};

struct StagedSolution {
  std::unique_ptr<VariableLayout> layout;  // the returned point
  std::unique_ptr<CrossGridMap> map;
  HomotopyResult result;
};

struct StagedSolveOptions {
  // Mesh continuation: a multi-rate mesh with more coarse segments than this, started
  // from the guess, starts from the half mesh's solution. Measured on the HL-20 from the
  // guess: 24/96 converges, 48/192 stalls in its first stage (800 iterations, max scaled
  // defect 2.2e-3).
  int cold_coarse_segments = 24;
  // Scheme transfer: the standard n-segment scheme's fallback start is the two-timescale
  // n/seed_ratio x seed_ratio first stage (the paper's ratio).
  int seed_ratio = 4;
};

// The guess on `scheme`, boundary conditions applied.
template <typename Problem>
std::unique_ptr<VariableLayout> GuessLayout(const StagedProblem<Problem>& p,
                                            const Scheme& scheme) {
  std::unique_ptr<VariableLayout> layout = MakeLayout(p.problem.spec(), scheme);
  p.guess(layout.get());
  ApplyBoundaryConditions(p.problem.spec(), layout.get());
  return layout;
}

namespace internal {

inline bool IsSingleGrid(const Scheme& scheme) {
  return std::all_of(scheme.segments.begin(), scheme.segments.end(),
                     [&](int n) { return n == scheme.segments.front(); });
}

// Copies every value of `from` into `to` (the same scheme) in place: a transcription
// built on `to` keeps pointing at its storage.
inline void CopyValues(const VariableLayout& from, VariableLayout* to) {
  const double* begin = from.final_time() - from.FinalTimeOffset();
  std::copy(begin, begin + from.num_parameters(),
            to->final_time() - to->FinalTimeOffset());
}

}  // namespace internal

// RunHomotopy on p.scheme from `start` (a layout of p.scheme; nullptr: the guess), with
// the strategies above when it starts from the guess. The result's iterations and
// message include the stages it ran before.
template <typename Problem>
StagedSolution SolveStaged(const StagedProblem<Problem>& p,
                           std::unique_ptr<VariableLayout> start,
                           HomotopySettings settings,
                           const std::function<void(const HomotopyStep&)>& progress,
                           const StagedSolveOptions& options = {}) {
  const bool from_guess = start == nullptr;
  StagedSolution solution;
  solution.layout = from_guess ? GuessLayout(p, p.scheme) : std::move(start);
  solution.map = MakeCrossGridMap(*solution.layout);
  const ProblemSpec& spec = p.problem.spec();

  const int segments = p.scheme.segments.front();
  const int seed_ratio = options.seed_ratio;
  // Both strategies are for the paper's equal-segment meshes; a refined mesh starts from
  // a solution anyway (mesh_refinement.h).
  const bool equal_segments = !p.scheme.refined();
  if (from_guess && equal_segments && internal::IsSingleGrid(p.scheme) &&
      segments % seed_ratio == 0 && segments > seed_ratio) {
    const HomotopySettings first_stage_only = [&] {
      HomotopySettings s = settings;
      s.max_steps = 1;
      s.fallback_start = nullptr;
      s.diagnose_infeasibility = false;  // the caller diagnoses, if it fails
      s.smoothing_weight = 0;            // a seed's first stage: nothing to smooth yet
      return s;
    }();
    settings.fallback_start = [&p, first_stage_only, segments,
                               seed_ratio](VariableLayout* to) {
      const Scheme seed_scheme = TwoTimescaleScheme(
          static_cast<int>(p.scheme.segments.size()), segments / seed_ratio, seed_ratio);
      std::unique_ptr<VariableLayout> seed = GuessLayout(p, seed_scheme);
      std::unique_ptr<CrossGridMap> seed_map = MakeCrossGridMap(*seed);
      const HomotopyResult r =
          RunHomotopy(p.problem, *seed_map, seed.get(), first_stage_only, nullptr);
      const std::string from = "the " + seed_scheme.Describe() + " first stage";
      if (!r.feasible) return HomotopySettings::Start{from, false, r.solver_iterations};
      TransferToFinestGrid(p.problem, *seed, *seed_map, to);
      ApplyBoundaryConditions(p.problem.spec(), to);
      return HomotopySettings::Start{from, true, r.solver_iterations};
    };
  }

  if (from_guess && !p.alternatives.empty()) {
    HomotopySettings first_stage_only = settings;
    first_stage_only.max_steps = 1;
    first_stage_only.fallback_start = nullptr;
    first_stage_only.diagnose_infeasibility = false;
    first_stage_only.smoothing_weight = 0;
    settings.fallback_start = [&p, &progress, first_stage_only,
                               next = settings.fallback_start](VariableLayout* to) {
      int iterations = 0;
      std::string tried;
      for (const AlternativeGuess& alternative : p.alternatives) {
        std::unique_ptr<VariableLayout> layout = MakeLayout(p.problem.spec(), p.scheme);
        alternative.fill(layout.get());
        ApplyBoundaryConditions(p.problem.spec(), layout.get());
        std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
        const std::string name = alternative.name;
        const HomotopyResult r =
            RunHomotopy(p.problem, *map, layout.get(), first_stage_only,
                        [&progress, &name](const HomotopyStep& step) {
                          if (!progress) return;
                          HomotopyStep labelled = step;
                          labelled.stage = name + " " + step.stage;
                          progress(labelled);
                        });
        iterations += r.solver_iterations;
        if (r.feasible) {
          internal::CopyValues(*layout, to);
          return HomotopySettings::Start{"the " + name, true, iterations};
        }
        tried += (tried.empty() ? "the " : ", the ") + name;
      }
      if (next) {
        HomotopySettings::Start s = next(to);
        s.solver_iterations += iterations;
        if (!s.found) s.from = tried + (s.from.empty() ? "" : ", " + s.from);
        return s;
      }
      return HomotopySettings::Start{tried, false, iterations};
    };
  }

  std::string seeded_from;
  int seed_iterations = 0;
  const bool halvable = std::all_of(p.scheme.segments.begin(), p.scheme.segments.end(),
                                    [](int n) { return n % 2 == 0; });
  if (from_guess && equal_segments && !internal::IsSingleGrid(p.scheme) &&
      segments > options.cold_coarse_segments && halvable) {
    StagedProblem<Problem> half = p;
    for (int& n : half.scheme.segments) n /= 2;
    const std::string name = half.scheme.Describe();
    const StagedSolution seed = SolveStaged(
        half, nullptr, settings,
        [&progress, &name](const HomotopyStep& step) {
          if (!progress) return;
          HomotopyStep labelled = step;
          labelled.stage = name.substr(name.rfind(' ') + 1) + " " + step.stage;
          progress(labelled);
        },
        options);
    seed_iterations = seed.result.solver_iterations;
    if (seed.result.feasible) {
      ResampleLayout(p.problem, *seed.layout, *seed.map, solution.layout.get());
      ApplyBoundaryConditions(spec, solution.layout.get());
      // Named by the problem's objective state (for the HL-20, V).
      const std::string objective = spec.state(spec.objective_state).name + "(T)";
      char buffer[240];
      std::snprintf(buffer, sizeof buffer,
                    "mesh continuation from the %s solution (%s %.4f, %d iterations); ",
                    name.c_str(), objective.c_str(), seed.result.objective,
                    seed_iterations);
      seeded_from = buffer;
    } else {
      seeded_from = "mesh continuation: the " + name +
                    " solve found no feasible point (" + std::to_string(seed_iterations) +
                    " iterations), started from the guess; ";
    }
  }
  solution.result =
      RunHomotopy(p.problem, *solution.map, solution.layout.get(), settings, progress);
  solution.result.solver_iterations += seed_iterations;
  solution.result.message = seeded_from + solution.result.message;
  return solution;
}

// The same NLP solved by IPOPT (src/solve/ipopt_solver.h) from `start` (nullptr: the
// guess). Reported as a one-step homotopy (stage "ipopt"): converged means IPOPT's status
// is Solve_Succeeded or Solved_To_Acceptable_Level; feasible is checked at the returned
// point with the homotopy's acceptance test (CheckFeasibility, same tolerances).
// `start_name` says where the start came from, for the message.
template <typename Problem>
StagedSolution SolveStagedWithIpopt(const StagedProblem<Problem>& p,
                                    std::unique_ptr<VariableLayout> start,
                                    const std::string& start_name,
                                    const IpoptSettings& settings,
                                    IpoptOutcome* outcome = nullptr) {
  const ProblemSpec& spec = p.problem.spec();
  const bool from_guess = start == nullptr;
  StagedSolution solution;
  solution.layout = from_guess ? GuessLayout(p, p.scheme) : std::move(start);
  solution.map = MakeCrossGridMap(*solution.layout);
  IpoptOutcome o;
  {
    TranscriptionOptions nlp_options;
    nlp_options.bounds = BoundsMode::kCeresBounds;
    nlp_options.constraint_functions = true;
    const Transcription nlp =
        BuildTranscription(p.problem, *solution.map, solution.layout.get(), nlp_options);
    IpoptSettings with_duals = settings;
    if (settings.start_duals_from_estimate && !from_guess) {
      const MultiplierEstimate m =
          EstimateMultipliersAt(p.problem, *solution.map, solution.layout.get());
      IpoptDuals d = IpoptDualStart(m, spec, *solution.layout);
      with_duals.start_lambda = std::move(d.lambda);
      with_duals.start_z_lower = std::move(d.z_lower);
      with_duals.start_z_upper = std::move(d.z_upper);
    }
    o = SolveWithIpopt(nlp, spec, solution.layout.get(), with_duals);
  }
  // The acceptance test of the homotopy, on its own residuals (hinges, bound rows).
  const HomotopySettings acceptance;
  const Transcription check =
      BuildTranscription(p.problem, *solution.map, solution.layout.get(), {});
  HomotopyResult& r = solution.result;
  r.report = CheckFeasibility(check);
  r.feasible =
      r.report.feasible(acceptance.defect_tolerance, acceptance.violation_tolerance);
  r.converged = o.succeeded;
  r.interrupted = o.interrupted;
  r.objective = o.objective;
  r.solver_iterations = o.iterations;
  HomotopyStep step;
  step.stage = "ipopt";
  step.target = std::numeric_limits<double>::infinity();
  step.cost = r.report.cost;
  step.max_scaled_defect = r.report.defect.value;
  step.max_path_violation = r.report.path.value;
  step.iterations = o.iterations;
  step.seconds = o.seconds;
  step.feasible = r.feasible;
  step.objective = o.objective;
  r.steps.push_back(step);
  std::string from = from_guess ? "cold from the guess" : "warm from " + start_name;
  if (!from_guess)
    from += settings.start_duals_from_estimate
                ? ", multipliers from the least-squares estimate there"
                : ", primal point only";
  r.message = "IPOPT " + o.status + " after " + std::to_string(o.iterations) +
              " iterations, " + from +
              (settings.hessian == IpoptHessian::kExact
                   ? " (exact Hessian by differences of the Jacobian, MUMPS)"
                   : " (limited-memory Hessian, MUMPS)");
  if (outcome != nullptr) *outcome = o;
  return solution;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_STAGED_SOLVE_H_
