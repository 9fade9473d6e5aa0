// Solve strategies that work for any problem (solve-strategy.md): a solve from the
// problem's guess on a fine multi-rate mesh first solves the half mesh (recursively) and
// starts from it (mesh continuation); a standard (single-grid) scheme whose first stage
// stalls from the guess is started from the two-timescale first stage on the same fine
// grid (scheme transfer); when no guess gives a feasible first stage, or a warm start
// holds other boundary values than the problem's, the boundary conditions are moved from
// a solved neighbour's values to the problem's in steps (boundary-condition
// continuation). The problem supplies its guess on any mesh (and its neighbour); the rest
// is here. IPOPT on the same NLP is here too, with the homotopy's own acceptance test.
#ifndef TTC_SRC_SOLVE_STAGED_SOLVE_H_
#define TTC_SRC_SOLVE_STAGED_SOLVE_H_

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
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

// A feasible point of a neighbour of the problem: the same problem (states, bounds,
// dynamics) with other boundary values, on the scheme asked for.
struct NeighbourPoint {
  std::unique_ptr<VariableLayout> layout;  // nullptr when none was found
  bool feasible = false;
  int solver_iterations = 0;
};

// How to get a solved neighbour: from the problem's own first-stage settings (one stage,
// no fallback, no diagnosis) and the progress callback (its stages are named by the
// caller).
struct BoundaryNeighbour {
  std::string name;  // for the progress table and messages: "paper's case"
  std::function<NeighbourPoint(const Scheme&, const HomotopySettings&,
                               const std::function<void(const HomotopyStep&)>&)>
      solve;
};

// An easier variant of a problem for model continuation: the same spec (states, bounds,
// boundary values, objective) with another model, e.g. one whose kinks are smoothed.
template <typename Problem>
struct EasierModel {
  std::string name;  // for the progress table and messages: "e=8"
  std::shared_ptr<const Problem> problem;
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
  // When no guess (nor alternative) gives a feasible first stage: its solved point is
  // the start of boundary-condition continuation (ContinueBoundaryConditions) to this
  // problem's boundary values; before the scheme transfer. Empty `solve`: none.
  BoundaryNeighbour neighbour = {};
  // Model continuation, easiest first: each is solved in turn (the first from the start
  // given, with the strategies here), each from the one before's point, and the problem
  // itself last from the last one's. Empty: the problem alone.
  std::vector<EasierModel<Problem>> easier_models = {};
};

struct StagedSolution {
  std::unique_ptr<VariableLayout> layout;  // the returned point
  std::unique_ptr<CrossGridMap> map;
  HomotopyResult result;
};

// Boundary-condition continuation's steps: a fraction of the way from the neighbour's
// boundary values to the problem's, the whole way first, halved after a step that finds
// no feasible point (down to 2^-halvings), doubled after one that does (up to the rest
// of the way), `max_tries` steps solved at most. Each try is a first stage of up to
// HomotopySettings::feasibility_iterations.
struct ContinuationSettings {
  int halvings = 3;
  int max_tries = 6;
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
  ContinuationSettings continuation;
};

// How boundary-condition continuation went.
struct ContinuationOutcome {
  bool reached = false;  // the layout is feasible at the problem's boundary values
  std::vector<double> fractions;  // of the way, of each feasible step, in order
  int tries = 0;                  // steps solved, feasible or not
  int solver_iterations = 0;
  // "2 steps (0.5, 1) in 3 tries": for messages.
  std::string Describe() const {
    std::string s = std::to_string(fractions.size()) +
                    (fractions.size() == 1 ? " step (" : " steps (");
    for (size_t i = 0; i < fractions.size(); ++i) {
      char b[24];
      std::snprintf(b, sizeof b, "%s%.4g", i ? ", " : "", fractions[i]);
      s += b;
    }
    return s + ") in " + std::to_string(tries) + (tries == 1 ? " try" : " tries");
  }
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

// `settings` for a first stage alone: one feasibility stage, nothing after it.
inline HomotopySettings FirstStageOnly(HomotopySettings s) {
  s.max_steps = 1;
  s.fallback_start = nullptr;
  s.diagnose_infeasibility = false;  // the caller diagnoses, if it fails
  s.smoothing_weight = 0;            // nothing to smooth yet
  s.objective_step = ObjectiveStepKind::kBoundBisection;  // no objective stage
  return s;
}

// The largest scaled difference between the layout's end values and the problem's
// boundary values: 0 when the layout already holds them.
inline double BoundaryValueDistance(const ProblemSpec& spec,
                                    const VariableLayout& layout) {
  double d = 0;
  for (const auto& [conditions, at_end] : {std::pair{&spec.initial_conditions, false},
                                           std::pair{&spec.final_conditions, true}}) {
    for (const FixedState& c : *conditions) {
      const VariableLayout::StateLocation w = layout.LocateState(c.state);
      const int node = at_end ? layout.grid(w.group).num_nodes() - 1 : 0;
      d = std::max(d, std::abs(layout.state(w.group, node)[w.component] - c.value) /
                          spec.state(c.state).scale);
    }
  }
  return d;
}

// `progress` for a nested solve: each step is reported with `prefix` before its stage
// name ("bisected feasibility"), so the table says which stage a step belongs to.
inline std::function<void(const HomotopyStep&)> LabelledProgress(
    const std::function<void(const HomotopyStep&)>& progress, std::string prefix) {
  if (!progress) return nullptr;
  return [progress, prefix = std::move(prefix)](const HomotopyStep& step) {
    HomotopyStep labelled = step;
    labelled.stage = prefix + " " + step.stage;
    progress(labelled);
  };
}

}  // namespace internal

// Boundary-condition continuation: `layout` holds a point (feasible, ideally) of the
// problem with other boundary values, those at its end nodes. They are moved toward the
// problem's in steps (ContinuationSettings), each a first stage (`first_stage`, as
// FirstStageOnly gives) warm-started from the last feasible point under the boundary
// values that fraction of the way there. The progress table names each try
// "bc continuation K (F)", F the fraction reached if it is feasible. On success `layout`
// holds the feasible point at the problem's boundary values; otherwise the last feasible
// point reached (not at them).
template <typename Problem>
ContinuationOutcome ContinueBoundaryConditions(
    const Problem& problem, VariableLayout* layout, const HomotopySettings& first_stage,
    const std::function<void(const HomotopyStep&)>& progress,
    const ContinuationSettings& settings = {}) {
  const ProblemSpec& spec = problem.spec();
  std::vector<FixedState> from_initial = spec.initial_conditions,
                          from_final = spec.final_conditions;
  for (const auto& [conditions, at_end] :
       {std::pair{&from_initial, false}, std::pair{&from_final, true}}) {
    for (FixedState& c : *conditions) {
      const VariableLayout::StateLocation w = layout->LocateState(c.state);
      const int node = at_end ? layout->grid(w.group).num_nodes() - 1 : 0;
      c.value = layout->state(w.group, node)[w.component];
    }
  }
  ContinuationOutcome out;
  const double smallest_step = std::ldexp(1.0, -settings.halvings);
  double reached = 0, step = 1;
  while (reached < 1 && out.tries < settings.max_tries && step >= smallest_step) {
    if (first_stage.stop_requested && first_stage.stop_requested()) break;
    const double fraction = std::min(1.0, reached + step);
    ProblemSpec at = spec;
    for (size_t i = 0; i < at.initial_conditions.size(); ++i)
      at.initial_conditions[i].value +=
          (1 - fraction) * (from_initial[i].value - at.initial_conditions[i].value);
    for (size_t i = 0; i < at.final_conditions.size(); ++i)
      at.final_conditions[i].value +=
          (1 - fraction) * (from_final[i].value - at.final_conditions[i].value);
    const WithSpec<Problem> stepped(problem, std::move(at));
    VariableLayout trial = *layout;
    ApplyBoundaryConditions(stepped.spec(), &trial);
    const std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(trial);
    ++out.tries;
    char name[48];
    std::snprintf(name, sizeof name, "bc continuation %d (%.4g)", out.tries, fraction);
    const std::string label = name;
    const HomotopyResult r = RunHomotopy(stepped, *map, &trial, first_stage,
                                         [&progress, &label](const HomotopyStep& s) {
                                           if (!progress) return;
                                           HomotopyStep labelled = s;
                                           labelled.stage = label;
                                           progress(labelled);
                                         });
    out.solver_iterations += r.solver_iterations;
    if (r.interrupted) break;
    if (r.feasible) {
      internal::CopyValues(trial, layout);
      reached = fraction;
      out.fractions.push_back(fraction);
      step = std::min(2 * step, 1 - reached);
    } else {
      step *= 0.5;
    }
  }
  out.reached = reached == 1;
  return out;
}

template <typename Problem>
StagedSolution SolveStaged(const StagedProblem<Problem>& p,
                           std::unique_ptr<VariableLayout> start,
                           HomotopySettings settings,
                           const std::function<void(const HomotopyStep&)>& progress,
                           const StagedSolveOptions& options = {});

namespace internal {

// Model continuation (StagedProblem::easier_models): each easier model's whole homotopy
// in turn, then the problem's from the last feasible point. The easier models' solves
// run no smoothing stage (it is for the problem's own point). If an easier model finds
// no feasible point the continuation stops there and the next model starts from the
// last feasible point (the original start if none was).
template <typename Problem>
StagedSolution SolveThroughEasierModels(
    const StagedProblem<Problem>& p, std::unique_ptr<VariableLayout> start,
    const HomotopySettings& settings,
    const std::function<void(const HomotopyStep&)>& progress,
    const StagedSolveOptions& options) {
  HomotopySettings easier_settings = settings;
  easier_settings.smoothing_weight = 0;
  easier_settings.null_space_smoothing.max_steps = 0;
  easier_settings.known_unreached_bound = -std::numeric_limits<double>::infinity();
  const std::string objective =
      p.problem.spec().state(p.problem.spec().objective_state).name;
  std::unique_ptr<VariableLayout> point = std::move(start);  // nullptr: the guess
  int iterations = 0;
  std::string path;
  // Each next model's first stage is held at the last feasible V(T) (tracking the
  // optimum as the model changes); HomotopySettings::first_stage_bound. The first
  // model's, at the caller's (a carried start's: problems/hl20/hl20_solve.cc).
  double tracked = settings.first_stage_bound;
  for (size_t k = 0; k < p.easier_models.size(); ++k) {
    const EasierModel<Problem>& model = p.easier_models[k];
    const bool last = k + 1 == p.easier_models.size();
    easier_settings.first_stage_bound = tracked;
    if (last && settings.finish_on_easier_model) {
      easier_settings.smoothing_weight = settings.smoothing_weight;
      easier_settings.null_space_smoothing = settings.null_space_smoothing;
    }
    const StagedProblem<Problem> easier{*model.problem, p.guess, p.scheme, p.alternatives,
                                        p.neighbour};
    const std::string& name = model.name;
    StagedSolution s =
        SolveStaged(easier, point ? std::make_unique<VariableLayout>(*point) : nullptr,
                    easier_settings, internal::LabelledProgress(progress, name), options);
    if (s.result.feasible) tracked = s.result.objective + settings.violation_tolerance;
    iterations += s.result.solver_iterations;
    char text[160];
    if (s.result.feasible) {
      std::snprintf(text, sizeof text, "%s%s %s(T) %.4f", path.empty() ? "" : ", ",
                    name.c_str(), objective.c_str(), s.result.objective);
    } else {
      std::snprintf(text, sizeof text, "%s%s no feasible point", path.empty() ? "" : ", ",
                    name.c_str());
    }
    path += text;
    if (s.result.interrupted || (settings.stop_requested && settings.stop_requested())) {
      s.result.message =
          "model continuation interrupted at " + name + "; " + s.result.message;
      s.result.solver_iterations = iterations;
      s.result.feasible = false;  // of an easier model, not of the problem
      return s;  // with its own point, which the next model would have started from
    }
    if (!s.result.feasible) break;
    if (last && settings.finish_on_easier_model) {
      s.result.easier_model = name;
      s.result.solver_iterations = iterations;
      s.result.message = "solved on the easier model " + name +
                         " only (model continuation: " + path + ", " +
                         std::to_string(iterations) + " iterations); " + s.result.message;
      return s;
    }
    point = std::move(s.layout);
  }
  StagedProblem<Problem> plain = p;
  plain.easier_models.clear();
  HomotopySettings tracking = settings;
  tracking.first_stage_bound = tracked;
  tracking.finish_on_easier_model = false;
  StagedSolution out = SolveStaged(plain, std::move(point), tracking, progress, options);
  out.result.solver_iterations += iterations;
  out.result.message = "model continuation (" + path + ", " + std::to_string(iterations) +
                       " iterations); " + out.result.message;
  return out;
}

}  // namespace internal

// RunHomotopy on p.scheme from `start` (a layout of p.scheme; nullptr: the guess), with
// the strategies above when it starts from the guess, after the easier models' if it has
// any. The result's iterations and message include the stages it ran before.
template <typename Problem>
StagedSolution SolveStaged(const StagedProblem<Problem>& p,
                           std::unique_ptr<VariableLayout> start,
                           HomotopySettings settings,
                           const std::function<void(const HomotopyStep&)>& progress,
                           const StagedSolveOptions& options) {
  if (!p.easier_models.empty())
    return internal::SolveThroughEasierModels(p, std::move(start), settings, progress,
                                              options);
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
    const HomotopySettings first_stage_only = internal::FirstStageOnly(settings);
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

  if (from_guess && p.neighbour.solve) {
    const HomotopySettings first_stage = internal::FirstStageOnly(settings);
    const ContinuationSettings continuation = options.continuation;
    settings.fallback_start = [&p, &progress, first_stage, continuation,
                               next = settings.fallback_start](VariableLayout* to) {
      const std::string& name = p.neighbour.name;
      NeighbourPoint n = p.neighbour.solve(p.scheme, first_stage,
                                           internal::LabelledProgress(progress, name));
      int iterations = n.solver_iterations;
      std::string tried;
      std::shared_ptr<const VariableLayout> closest;
      if (!n.feasible || n.layout == nullptr) {
        tried = "the " + name + " (no feasible point)";
      } else if (internal::BoundaryValueDistance(p.problem.spec(), *n.layout) == 0) {
        tried = "the " + name + " (the same boundary values)";
      } else {
        const ContinuationOutcome c = ContinueBoundaryConditions(
            p.problem, n.layout.get(), first_stage, progress, continuation);
        iterations += c.solver_iterations;
        const std::string what =
            "boundary-condition continuation from the " + name + ", " + c.Describe();
        if (c.reached) {
          internal::CopyValues(*n.layout, to);
          return HomotopySettings::Start{what, true, iterations};
        }
        tried = what + " not reaching the problem's";
        // Its last feasible point (at boundary values part of the way) starts the
        // diagnosis if nothing else is found.
        if (!c.fractions.empty()) closest = std::move(n.layout);
      }
      if (next) {
        HomotopySettings::Start s = next(to);
        s.solver_iterations += iterations;
        if (!s.found) {
          s.from = tried + (s.from.empty() ? "" : ", " + s.from);
          if (!s.closest) s.closest = closest;
        }
        return s;
      }
      return HomotopySettings::Start{tried, false, iterations, closest};
    };
  }

  if (from_guess && !p.alternatives.empty()) {
    const HomotopySettings first_stage_only = internal::FirstStageOnly(settings);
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
                        internal::LabelledProgress(progress, name));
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
        internal::LabelledProgress(progress, name.substr(name.rfind(' ') + 1)), options);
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
  // A warm start at other boundary values than the problem's: moved to them in steps
  // (the whole way first, as a plain warm start would), from its own end values.
  if (!from_guess && internal::BoundaryValueDistance(spec, *solution.layout) > 0) {
    const ContinuationOutcome c = ContinueBoundaryConditions(
        p.problem, solution.layout.get(), internal::FirstStageOnly(settings), progress,
        options.continuation);
    seed_iterations += c.solver_iterations;
    seeded_from = "boundary-condition continuation from the start's boundary values, " +
                  c.Describe() + (c.reached ? "; " : ", not reaching the problem's; ");
    ApplyBoundaryConditions(spec, solution.layout.get());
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
  double start_error = std::numeric_limits<double>::quiet_NaN();
  std::string estimate_failure;  // why the start has no certificate, if it has none
  IpoptSettings with_duals = settings;
  {
    TranscriptionOptions nlp_options;
    nlp_options.bounds = BoundsMode::kCeresBounds;
    nlp_options.constraint_functions = true;
    const Transcription nlp =
        BuildTranscription(p.problem, *solution.map, solution.layout.get(), nlp_options);
    if (!from_guess && (settings.warm || settings.start_duals_from_estimate)) {
      // The certificate at the start: the duals (unless primal only) and the barrier.
      // A primal-only start does without it if it cannot be estimated (the barrier
      // then stays settings.warm_mu_init).
      MultiplierEstimate m;
      try {
        m = EstimateMultipliersAt(p.problem, *solution.map, solution.layout.get(),
                                  CertificateMultiplierOptions());
        with_duals.warm_mu_init =
            settings.warm_mu_fixed > 0
                ? settings.warm_mu_fixed
                : WarmStartBarrier(m, settings.tolerance, settings.warm_mu_init);
        start_error = m.first_order_error();
      } catch (const std::exception& e) {
        if (settings.start_duals_from_estimate) throw;
        estimate_failure = e.what();
      }
      if (settings.start_duals_from_estimate) {
        IpoptDuals d = IpoptDualStart(m, spec, *solution.layout);
        with_duals.start_lambda = std::move(d.lambda);
        with_duals.start_z_lower = std::move(d.z_lower);
        with_duals.start_z_upper = std::move(d.z_upper);
      }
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
  if (!from_guess && settings.warm) {
    char barrier[120];
    std::snprintf(barrier, sizeof barrier, ", barrier from mu %.1e",
                  with_duals.warm_mu_init);
    from += barrier;
    if (estimate_failure.empty()) {
      std::snprintf(barrier, sizeof barrier, " (the start's first-order error %.1e)",
                    start_error);
      from += barrier;
    } else {
      from += " (no certificate at the start: " + estimate_failure + ")";
    }
  }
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
