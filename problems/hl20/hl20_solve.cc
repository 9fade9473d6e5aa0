#include "problems/hl20/hl20_solve.h"

#include <algorithm>
#include <cstdio>
#include <limits>

#include "src/mesh_resample.h"
#include "src/scheme_transfer.h"

namespace ttc::hl20 {
namespace {

std::unique_ptr<VariableLayout> GuessLayout(const Hl20Setup& setup,
                                            const Scheme& scheme) {
  std::unique_ptr<VariableLayout> layout = MakeLayout(setup.problem.spec(), scheme);
  FillGuess(setup.guess, layout.get());
  ApplyBoundaryConditions(setup.problem.spec(), layout.get());
  return layout;
}

}  // namespace

std::unique_ptr<VariableLayout> MakeStartLayout(const Hl20Setup& setup,
                                                const Hl20Start& start) {
  if (start.warm_start == nullptr) return GuessLayout(setup, setup.scheme);
  const Scheme file_scheme = start.warm_start->scheme();
  if (file_scheme.segments != setup.scheme.segments) {
    throw std::invalid_argument("--warm-start " + start.warm_start_name +
                                ": its scheme (" + file_scheme.Describe() +
                                ") is not the one to solve (" + setup.scheme.Describe() +
                                ")");
  }
  std::unique_ptr<VariableLayout> layout = MakeLayout(setup.problem.spec(), setup.scheme);
  LoadIntoLayout(*start.warm_start, setup.problem.spec(), layout.get());
  // The problem file's boundary values are what is solved, whatever the file held.
  ApplyBoundaryConditions(setup.problem.spec(), layout.get());
  return layout;
}

namespace {

bool IsSingleGrid(const Scheme& scheme) {
  for (int n : scheme.segments) {
    if (n != scheme.segments.front()) return false;
  }
  return true;
}

}  // namespace

Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress,
                       const Hl20Start& start) {
  Hl20Solution solution;
  solution.layout = MakeStartLayout(setup, start);
  solution.map = MakeCrossGridMap(*solution.layout);
  settings.bracket = setup.bracket;
  settings.first_step = setup.first_step;

  const int segments = setup.scheme.segments.front();
  constexpr int kSeedRatio = 4;  // the paper's
  if (start.warm_start == nullptr && IsSingleGrid(setup.scheme) &&
      segments % kSeedRatio == 0 && segments > kSeedRatio) {
    const HomotopySettings first_stage_only = [&] {
      HomotopySettings s = settings;
      s.max_steps = 1;
      s.fallback_start = nullptr;
      return s;
    }();
    settings.fallback_start = [&setup, first_stage_only, segments](VariableLayout* to) {
      const Scheme seed_scheme =
          TwoTimescaleScheme(static_cast<int>(setup.scheme.segments.size()),
                             segments / kSeedRatio, kSeedRatio);
      std::unique_ptr<VariableLayout> seed = GuessLayout(setup, seed_scheme);
      std::unique_ptr<CrossGridMap> seed_map = MakeCrossGridMap(*seed);
      const HomotopyResult r =
          RunHomotopy(setup.problem, *seed_map, seed.get(), first_stage_only, nullptr);
      const std::string from = "the " + seed_scheme.Describe() + " first stage";
      if (!r.feasible) return HomotopySettings::Start{from, false, r.solver_iterations};
      TransferToFinestGrid(setup.problem, *seed, *seed_map, to);
      ApplyBoundaryConditions(setup.problem.spec(), to);
      return HomotopySettings::Start{from, true, r.solver_iterations};
    };
  }
  // Mesh continuation (solve-strategy.md): a multi-rate mesh with more than
  // kColdCoarseSegments coarse segments starts from the solution of the mesh with half
  // the segments of every group, recursively, resampled (src/mesh_resample.h). Measured
  // from the guess: 24/96 converges, 48/192 stalls in its first stage (800 iterations,
  // max scaled defect 2.2e-3).
  constexpr int kColdCoarseSegments = 24;
  std::string seeded_from;
  int seed_iterations = 0;
  const bool halvable =
      std::all_of(setup.scheme.segments.begin(), setup.scheme.segments.end(),
                  [](int n) { return n % 2 == 0; });
  if (start.warm_start == nullptr && !IsSingleGrid(setup.scheme) &&
      setup.scheme.segments.front() > kColdCoarseSegments && halvable) {
    Hl20Setup half = setup;
    for (int& n : half.scheme.segments) n /= 2;
    const std::string name = half.scheme.Describe();
    const Hl20Solution seed =
        SolveHl20(half, settings, [&progress, &name](const HomotopyStep& step) {
          if (!progress) return;
          HomotopyStep labelled = step;
          labelled.stage = name.substr(name.rfind(' ') + 1) + " " + step.stage;
          progress(labelled);
        });
    seed_iterations = seed.result.solver_iterations;
    if (seed.result.feasible) {
      ResampleLayout(setup.problem, *seed.layout, *seed.map, solution.layout.get());
      ApplyBoundaryConditions(setup.problem.spec(), solution.layout.get());
      char buffer[200];
      std::snprintf(
          buffer, sizeof buffer,
          "mesh continuation from the %s solution (V(tf) %.4f, %d iterations); ",
          name.c_str(), seed.result.objective, seed_iterations);
      seeded_from = buffer;
    } else {
      seeded_from = "mesh continuation: the " + name +
                    " solve found no feasible point (" + std::to_string(seed_iterations) +
                    " iterations), started from the guess; ";
    }
  }
  solution.result = RunHomotopy(setup.problem, *solution.map, solution.layout.get(),
                                settings, progress);
  solution.result.solver_iterations += seed_iterations;
  solution.result.message = seeded_from + solution.result.message;
  return solution;
}

Hl20Solution SolveHl20WithIpopt(const Hl20Setup& setup, const IpoptSettings& settings,
                                const Hl20Start& start, IpoptOutcome* outcome) {
  const ProblemSpec& spec = setup.problem.spec();
  Hl20Solution solution;
  solution.layout = MakeStartLayout(setup, start);
  solution.map = MakeCrossGridMap(*solution.layout);
  IpoptOutcome o;
  {
    TranscriptionOptions options;
    options.bounds = BoundsMode::kCeresBounds;
    options.constraint_functions = true;
    const Transcription nlp =
        BuildTranscription(setup.problem, *solution.map, solution.layout.get(), options);
    o = SolveWithIpopt(nlp, spec, solution.layout.get(), settings);
  }
  // The acceptance test of the homotopy, on its own residuals (hinges, bound rows).
  const HomotopySettings acceptance;
  const Transcription check =
      BuildTranscription(setup.problem, *solution.map, solution.layout.get(), {});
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
  const std::string from = start.warm_start == nullptr
                               ? "cold from the guess"
                               : "warm from " + start.warm_start_name;
  r.message = "IPOPT " + o.status + " after " + std::to_string(o.iterations) +
              " iterations, " + from +
              (settings.hessian == IpoptHessian::kExact
                   ? " (exact Hessian by differences of the Jacobian, MUMPS)"
                   : " (limited-memory Hessian, MUMPS)");
  if (outcome != nullptr) *outcome = o;
  return solution;
}

}  // namespace ttc::hl20
