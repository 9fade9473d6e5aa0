// Feasibility, then a homotopy toward the minimum of the objective state at the final
// time: an upper bound on it is lowered and bisected, each step warm-started from the
// last feasible point, until the optimum is bracketed (model.md section 5; issue: solve).
#ifndef TTC_SRC_SOLVE_HOMOTOPY_H_
#define TTC_SRC_SOLVE_HOMOTOPY_H_

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "src/solve/feasibility.h"
#include "src/solve/infeasibility.h"
#include "src/solve/objective_step.h"
#include "src/solve/smoothing_step.h"
#include "src/solve/solver_options.h"
#include "src/solve/sqp_step.h"
#include "src/solve/tangent_step.h"
#include "src/transcription/transcription.h"

namespace ttc {

// How the homotopy moves V(T) down from the first feasible point.
enum class ObjectiveStepKind {
  kBoundBisection,       // lower and bisect an upper bound on V(T) (model.md section 5)
  kAugmentedLagrangian,  // src/solve/objective_step.h, then a polish under the bound
  // The bound step with a predictor along the projected objective gradient
  // (src/solve/tangent_step.h), stopping on the first-order certificate or the bracket.
  kTangentPredictor,
  // From the first feasible point straight to the SQP steps (src/solve/sqp_step.h; the
  // tangent predictor's finish, TangentStepSettings::finish_steps of them), stopping on
  // the certificate. Measured on HL-20 smoothed 6/24 from the guess: certified after
  // 118 SQP tries and 53 Levenberg-Marquardt iterations (the first stage's), where the
  // predictor before the finish spent 7,375 (docs/objective-step.md).
  kSqp,
};

struct HomotopySettings {
  SolverSettings solver;             // first stage
  SolverSettings step_solver;        // homotopy steps
  int feasibility_iterations = 800;  // first stage, from the guess
  int step_iterations = 400;         // each homotopy step, warm-started
  double bracket = 0.1;              // stop when the optimum is bracketed this tightly
  double first_step = 0.1;   // decrease of the bound below the last feasible value
  double step_growth = 1.5;  // factor on that decrease after each success
  int max_steps = 40;
  // A bound on the objective that an earlier homotopy on the same mesh did not reach,
  // the start being that homotopy's point: the bisection starts with it as its lower
  // end (-inf: none). The mesh refinement's smoothing pass re-solves a mesh this way.
  double known_unreached_bound = -std::numeric_limits<double>::infinity();
  // Where that bound was not reached, when on another mesh (e.g. "40/163": the mesh
  // refinement's carried bracket, MeshRefinementSettings::carried_bracket_within); the
  // bracket's message then says so. "": this mesh.
  std::string known_unreached_on;
  // With known_unreached_on: the objective that mesh reached. The carried bound is used
  // only if the first stage ends no higher than this plus a tenth of the bracket: a
  // first stage that rose further is a point the carried bracket says nothing about,
  // and the bisection brackets on its own (measured on HL-20: a first stage 0.025 m/s
  // above the last mesh's V(T), held by the carried bound, ended 0.09 m/s higher).
  double known_reached_objective = std::numeric_limits<double>::infinity();
  // The first stage is solved under this upper bound on the objective (inf: none), for
  // a start that was feasible near it on another model; if that stage is not feasible
  // it is solved again from the start without the bound. Model continuation sets it to
  // the easier model's V(T): unbounded, the exact stage's first stage let V(T) rise by
  // 0.03-0.08 m/s on HL-20 6/24 (docs/kinks.md).
  double first_stage_bound = std::numeric_limits<double>::infinity();
  ObjectiveStepKind objective_step = ObjectiveStepKind::kBoundBisection;
  ObjectiveStepSettings augmented_lagrangian;  // for kAugmentedLagrangian
  TangentStepSettings tangent;                 // for kTangentPredictor and kSqp
  bool ceres_reports = false;  // print Ceres' FullReport of every step to stderr
  // Threads evaluating the homotopy's residual blocks (TranscriptionOptions::
  // evaluation_threads): byte-identical results, less wall time.
  int evaluation_threads = 1;
  // With model continuation (StagedProblem::easier_models): the last easier model's
  // homotopy, with these settings' smoothing stages, is the answer, and the problem's own
  // is not run (unless that model finds no feasible point: then the problem's runs, as
  // without this). The mesh refinement's first pass only
  // (MeshRefinementSettings::first_mesh_on_easier_model).
  bool finish_on_easier_model = false;
  // When the first stage does not reach feasibility from the guess: tries another start,
  // says what it was and whether it refilled the layout; if so, the first stage runs
  // once more from there. The messages name it either way.
  struct Start {
    std::string from;           // what was tried ("" when nothing was)
    bool found = false;         // the layout now holds it
    int solver_iterations = 0;  // spent on it
    // When not found: the point that came nearest (feasible at other boundary values,
    // e.g. where boundary-condition continuation stopped), or null. The infeasibility
    // diagnosis starts from it instead of the stalled guess: it meets the dynamics, so
    // the relaxed solve need only move the boundary values.
    std::shared_ptr<const VariableLayout> closest;
  };
  std::function<Start(VariableLayout*)> fallback_start;
  // Feasible means: max scaled defect and every violation (own units) at most these.
  double defect_tolerance = 1e-6;
  double violation_tolerance = 1e-6;
  // A step stops once feasible at this fraction of those tolerances: the margin keeps the
  // point feasible when it is restored and re-checked.
  double stop_margin = 0.1;
  // Smoothing stage after the bracket (docs/smoothing.md): with the objective bound held
  // at the value reached, minimize the constraint residuals plus w^2 x the squared
  // scaled second differences of every state over its group's nodes and every control
  // over its control points (TranscriptionOptions::smoothing_weight), for
  // w = smoothing_weight, then times smoothing_reduction down to smoothing_final_weight
  // (each to Ceres' convergence or smoothing_iterations); then without the smoothing,
  // polish back to feasibility under the same bound. The result keeps the smoothed point
  // only if that polish is feasible. Weight 0: no stage.
  double smoothing_weight = 0;
  double smoothing_final_weight = 1e-4;  // the last stage's weight (at least one stage)
  double smoothing_reduction = 0.1;
  int smoothing_iterations = 100;
  int smoothing_polish_iterations = 800;
  // Smoothing by steps inside the feasible set (src/solve/smoothing_step.h), after the
  // stage above if both are on, with the same bound held; max_steps 0: no stage.
  NullSpaceSmoothingSettings null_space_smoothing;
  // Polled every solver iteration; true ends the solve there (the parameters hold its
  // best iterate) and the homotopy after it, which returns the last feasible point
  // (or, in the feasibility stage, that best iterate).
  std::function<bool()> stop_requested;
  // When no feasible point is found: a minimal-violation solve names the constraints
  // that conflict (src/solve/infeasibility.h), in the message and the result.
  bool diagnose_infeasibility = true;
  InfeasibilitySettings diagnosis;
};

struct HomotopyStep {
  int step = 0;
  // "feasibility", "projection" (a start from a nearby model projected by Gauss-Newton),
  // "seeded", "bound", "polish", "tangent" (a predicted bound step), "finish" (an SQP
  // step), "al <weight>" (an augmented-Lagrangian subproblem), "smooth <weight>" or
  // "smooth-polish"
  std::string stage;
  double target = 0;  // objective upper bound (inf in the first stage)
  double cost = 0, max_scaled_defect = 0, max_path_violation = 0;
  double smoothing_cost = 0;  // FeasibilityReport::smoothing_cost (0 when off)
  int iterations = 0;
  // Gauss-Newton corrections computed before the step's LM solve (a tangent step's,
  // TangentStepSettings::corrections); each costs a Jacobian and a sparse QR.
  int corrections = 0;
  double seconds = 0;
  bool feasible = false;
  double objective = 0;  // value reached
  // Not feasible: the row furthest over its tolerance, FeasibilityReport::WorstViolation
  // ("objective bound 2.1e-06 at ..." names a step that met the constraints but not
  // the lowered bound). Empty when feasible.
  std::string worst;
};

struct HomotopyResult {
  bool converged = false;  // optimum bracketed to `bracket`
  bool feasible = false;   // the returned point, checked
  // Stopped by settings.stop_requested.
  bool interrupted = false;
  double objective = 0;
  double lower_bracket = -std::numeric_limits<double>::infinity();
  // lower_bracket is HomotopySettings::known_unreached_bound, not a step's failure here.
  bool lower_bracket_carried = false;
  int solver_iterations = 0;
  int corrections = 0;  // HomotopyStep::corrections, summed
  // The fallback start the first stage was restarted from (Start::from), "" if none.
  std::string started_from;
  // The easier model whose point this is (HomotopySettings::finish_on_easier_model),
  // "" when it is the problem's own.
  std::string easier_model;
  // The smoothing stage ran, and its polished point was feasible and is the result.
  bool smoothed = false;
  // The null-space smoothing stage's steps (empty when off); accepted > 0: its last
  // accepted point is the result.
  NullSpaceSmoothingOutcome null_space_smoothing;
  std::vector<HomotopyStep> steps;
  FeasibilityReport report;
  std::string message;
  InfeasibilityDiagnosis diagnosis;  // ran only when no feasible point was found
};

namespace internal {

// A stage that stalls with its cost below this is just short of the tolerances: a fresh
// solve from there (a polish) converges in a few iterations where the stalled one crept.
constexpr double kNearlyFeasibleCost = 1e-8;
// The same for a first stage: a failed first stage ends a refinement pass, so it gets
// its polish further out. Measured on an HL-20 variant's refinement (fresh-clone family
// run, docs/approach-family.md): six resampled starts stalled at cost 1.3e-8 to 4.3e-8
// (max scaled defect 7e-7 to 7e-5) and their passes failed without a polish.
constexpr double kNearlyFeasibleFirstStageCost = 1e-6;

// Stops when the point is feasible at the given tolerances, or when the cost has not
// improved by 1% in `patience` iterations (a step that will not become feasible).
class StopRule : public ceres::IterationCallback {
 public:
  StopRule(const Transcription& t, double defect_tolerance, double violation_tolerance,
           int patience)
      : inner_(t, defect_tolerance, violation_tolerance), patience_(patience) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (inner_(s) == ceres::SOLVER_TERMINATE_SUCCESSFULLY)
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    if (s.cost < 0.99 * best_cost_) {
      best_cost_ = s.cost;
      best_iteration_ = s.iteration;
    } else if (s.iteration - best_iteration_ > patience_) {
      // Not ABORT: that returns without the last iterate; the point is checked anyway.
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  FeasibleStopCallback inner_;
  int patience_;
  double best_cost_ = std::numeric_limits<double>::infinity();
  int best_iteration_ = 0;
};

// Ends a solve when asked to, with the best iterate in the parameter blocks. Not
// SOLVER_ABORT: Ceres 2.1 then leaves the blocks at the solve's starting point, even with
// update_state_every_iteration (tests/interrupt_test.cc shows both).
class StopRequest : public ceres::IterationCallback {
 public:
  explicit StopRequest(const std::function<bool()>& requested) : requested_(requested) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return requested_ && requested_() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                      : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<bool()>& requested_;
};

}  // namespace internal

// `layout` holds the guess on entry and the best feasible point found on return.
template <class Problem>
HomotopyResult RunHomotopy(const Problem& problem, const CrossGridMap& map,
                           VariableLayout* layout, const HomotopySettings& settings,
                           const std::function<void(const HomotopyStep&)>& progress) {
  const ProblemSpec& spec = problem.spec();
  double target = std::numeric_limits<double>::infinity();
  TranscriptionOptions options;
  options.objective_upper_bound = &target;
  options.evaluation_threads = settings.evaluation_threads;
  Transcription t = BuildTranscription(problem, map, layout, options);

  // Not a structured binding: C++17 lambdas cannot capture those.
  const VariableLayout::StateLocation where = layout->LocateState(spec.objective_state);
  const int last = layout->grid(where.group).num_nodes() - 1;
  auto objective = [&] { return layout->state(where.group, last)[where.component]; };

  HomotopyResult result;
  double* values = layout->state(0, 0);
  const int n = layout->num_parameters();
  std::vector<double> best(values, values + n);

  // Checks the current point on `t` and records it as one step.
  auto record = [&](const Transcription& t, const std::string& stage, int iterations,
                    double seconds, int corrections = 0) {
    HomotopyStep step;
    step.step = static_cast<int>(result.steps.size());
    step.stage = stage;
    step.target = target;
    step.iterations = iterations;
    step.corrections = corrections;
    result.corrections += corrections;
    step.seconds = seconds;
    const FeasibilityReport r = CheckFeasibility(t);
    step.cost = r.cost;
    step.smoothing_cost = r.smoothing_cost;
    step.max_scaled_defect = r.defect.value;
    step.max_path_violation = r.path.value;
    step.feasible =
        r.feasible_under_bound(settings.defect_tolerance, settings.violation_tolerance);
    if (!step.feasible)
      step.worst =
          r.WorstViolation(settings.defect_tolerance, settings.violation_tolerance);
    step.objective = objective();
    result.solver_iterations += step.iterations;
    result.steps.push_back(step);
    if (progress) progress(step);
    // Stages without an LM solve (projection, the SQP and tangent finish steps) have no
    // Ceres callback to notice a stop request: every recorded step checks.
    if (settings.stop_requested && settings.stop_requested()) result.interrupted = true;
    return step;
  };
  auto solve_on = [&](const Transcription& t, const std::string& stage,
                      int max_iterations, int corrections = 0, double corrected_at = 0) {
    const auto start = std::chrono::steady_clock::now();
    const bool first_stage = stage == "feasibility" || stage == "seeded";
    SolverSettings s = first_stage ? settings.solver : settings.step_solver;
    s.max_iterations = max_iterations;
    ceres::Solver::Options o = MakeSolverOptions(s);
    internal::StopRequest stop_request(settings.stop_requested);
    internal::StopRule stop(t, settings.stop_margin * settings.defect_tolerance,
                            settings.stop_margin * settings.violation_tolerance, 100);
    o.callbacks.push_back(&stop_request);
    // The smoothing stage starts feasible: it runs to Ceres' own convergence tests.
    if (stage.rfind("smooth ", 0) != 0) o.callbacks.push_back(&stop);
    o.update_state_every_iteration = true;
    ceres::Solver::Summary summary;
    ceres::Solve(o, t.problem.get(), &summary);
    if (settings.ceres_reports)
      std::fprintf(stderr, "%s\n", summary.FullReport().c_str());
    if (settings.stop_requested && settings.stop_requested()) result.interrupted = true;
    return record(t, stage, CompletedIterations(summary),
                  corrected_at + std::chrono::duration<double>(
                                     std::chrono::steady_clock::now() - start)
                                     .count(),
                  corrections);
  };
  auto solve = [&](const std::string& stage, int max_iterations) {
    return solve_on(t, stage, max_iterations);
  };

  // A first stage that stalls short of the tolerances (kNearlyFeasibleFirstStageCost)
  // gets one polish from where it stopped, as a bound step does: a fresh solve there
  // converges in a few iterations where the stalled one crept (measured on a resampled
  // mesh: docs/mesh-refinement.md).
  auto first_stage = [&](const std::string& stage) {
    HomotopyStep s = solve(stage, settings.feasibility_iterations);
    if (!s.feasible && !result.interrupted &&
        s.cost < internal::kNearlyFeasibleFirstStageCost)
      s = solve("polish", settings.step_iterations);
    return s;
  };
  HomotopyStep first;
  bool projected = false;
  if (std::isfinite(settings.first_stage_bound) &&
      (settings.objective_step == ObjectiveStepKind::kTangentPredictor ||
       settings.objective_step == ObjectiveStepKind::kSqp)) {
    // A start feasible on a nearby model, for the steps that move along the objective:
    // first the minimum-norm move onto this model's constraints (Gauss-Newton
    // corrections with V(T) free); the LM stages below only if that is not feasible.
    // Measured on HL-20 6/24 with the SQP steps through e = 1, 0.25, 0.0625: the LM
    // stage under the bound failed in 800 iterations at each model change and the
    // unbounded one restarted 0.3-0.6 m/s higher (docs/objective-step.md).
    const auto from = std::chrono::steady_clock::now();
    TranscriptionOptions probe_options;
    probe_options.constraint_functions = true;
    const Transcription probe = BuildTranscription(problem, map, layout, probe_options);
    NullSpaceSmoothingSettings projection;
    projection.active_tolerance = settings.tangent.multipliers.active_tolerance;
    projection.hold_objective = false;
    CorrectionOutcome c;
    try {
      c = CorrectOntoActiveConstraints(probe, spec, layout, projection,
                                       settings.tangent.projection_corrections,
                                       settings.tangent.correction_backtracks);
    } catch (const std::exception&) {
      // A point the corrections cannot evaluate: the check below fails it, and the LM
      // stages start from the start as given.
    }
    target = std::numeric_limits<double>::infinity();
    first = record(
        t, "projection", 0,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count(),
        c.tried);
    projected = first.feasible;
    if (!projected) std::copy(best.begin(), best.end(), values);  // the start, as given
  }
  target = settings.first_stage_bound;
  if (!projected) first = first_stage("feasibility");
  if (!projected && !first.feasible && std::isfinite(settings.first_stage_bound) &&
      !result.interrupted) {
    std::copy(best.begin(), best.end(), values);  // the start, as given
    target = std::numeric_limits<double>::infinity();
    first = first_stage("feasibility");
  }
  target = std::numeric_limits<double>::infinity();
  std::string started_from, tried_from;  // a fallback start that was used, or failed
  std::shared_ptr<const VariableLayout> closest;  // a failed fallback's nearest point
  if (!first.feasible && !result.interrupted && settings.fallback_start) {
    const HomotopySettings::Start start = settings.fallback_start(layout);
    result.solver_iterations += start.solver_iterations;
    if (start.found) {
      started_from = start.from;
    } else if (!start.from.empty()) {
      tried_from = start.from;
      closest = start.closest;
    }
    if (settings.stop_requested && settings.stop_requested()) result.interrupted = true;
    if (!started_from.empty() && !result.interrupted) {
      first = first_stage("seeded");
    }
  }
  if (!first.feasible) {
    result.report = CheckFeasibility(t);
    result.objective = objective();
    result.message = "no feasible point found from the guess (worst: " +
                     result.report.WorstViolation(settings.defect_tolerance,
                                                  settings.violation_tolerance) +
                     ")";
    if (!started_from.empty()) result.message += ", nor from " + started_from;
    if (!tried_from.empty())
      result.message += "; " + tried_from + " was not feasible either";
    if (settings.diagnose_infeasibility && !result.interrupted) {
      InfeasibilitySettings d = settings.diagnosis;
      d.stop_requested = settings.stop_requested;
      result.diagnosis = DiagnoseInfeasibility(problem, map, *layout, settings.solver, d);
      result.solver_iterations += result.diagnosis.iterations;
      // From the stalled point the relaxed solve may not meet the dynamics either; a
      // fallback's nearest point (feasible at other boundary values) then starts it
      // again. That answer is local: what it reports is about where that point stopped.
      bool from_closest = false;
      if (!result.diagnosis.dynamics_met && closest && !result.interrupted &&
          !(settings.stop_requested && settings.stop_requested())) {
        InfeasibilityDiagnosis again =
            DiagnoseInfeasibility(problem, map, *closest, settings.solver, d);
        result.solver_iterations += again.iterations;
        if (again.dynamics_met) {
          again.iterations += result.diagnosis.iterations;
          result.diagnosis = std::move(again);
          from_closest = true;
        }
      }
      result.message += std::string("; ") +
                        (from_closest ? "from the nearest point reached (feasible at "
                                        "other boundary values; a local answer): "
                                      : "") +
                        result.diagnosis.Summary();
    }
    return result;
  }
  best.assign(values, values + n);
  double hi = first.objective, lo = -std::numeric_limits<double>::infinity();
  bool lo_carried = false;  // lo is known_unreached_bound (no step has failed here)
  if (settings.known_unreached_bound < hi &&
      (settings.known_unreached_on.empty() ||
       hi <= settings.known_reached_objective + 0.1 * settings.bracket)) {
    lo = settings.known_unreached_bound;
    lo_carried = true;
  }
  double step = settings.first_step;
  const bool augmented_lagrangian =
      settings.objective_step == ObjectiveStepKind::kAugmentedLagrangian;
  ObjectiveStepOutcome al;
  bool al_polished = false;  // its point, polished under the bound it reached, is kept
  if (augmented_lagrangian && !result.interrupted) {
    internal::StopRequest stop_request(settings.stop_requested);
    auto al_record = [&](const std::string& stage, int iterations, double seconds) {
      const HomotopyStep s = record(t, stage, iterations, seconds);
      internal::ObjectiveStepRecord r;
      r.feasible = s.feasible;
      r.objective = s.objective;
      r.infeasibility = CheckFeasibility(t).max_scaled_residual;
      return r;
    };
    al = RunObjectiveStep(problem, map, layout, settings.augmented_lagrangian,
                          settings.step_solver, {&stop_request}, settings.stop_requested,
                          al_record);
    if (settings.stop_requested && settings.stop_requested()) result.interrupted = true;
    if (!result.interrupted) {
      // Back to feasibility with V(T) held at what the subproblems reached.
      target = objective() + settings.violation_tolerance;
      const HomotopyStep s = solve("polish", settings.step_iterations);
      if (s.feasible && !result.interrupted && s.objective < hi) {
        hi = std::min(s.objective, target);
        best.assign(values, values + n);
        al_polished = true;
      }
    }
    std::copy(best.begin(), best.end(), values);
  }
  const bool predictor = settings.objective_step == ObjectiveStepKind::kTangentPredictor;
  const bool sqp_only = settings.objective_step == ObjectiveStepKind::kSqp;
  const bool tangent = predictor || sqp_only;  // the SQP steps follow both
  while (!augmented_lagrangian && !tangent && !result.interrupted &&
         static_cast<int>(result.steps.size()) < settings.max_steps) {
    if (std::isfinite(lo) && hi - lo <= settings.bracket) break;
    target = std::isfinite(lo) ? 0.5 * (lo + hi) : hi - step;
    std::copy(best.begin(), best.end(), values);
    HomotopyStep s = solve("bound", settings.step_iterations);
    if (result.interrupted) break;  // a step cut short says nothing about its bound
    if (!s.feasible && s.objective < hi - 0.1 * settings.bracket &&
        s.cost < internal::kNearlyFeasibleCost) {
      // A step that moved V(tf) down but stalled short of the tolerances: hold the bound
      // where it got to and polish; the tail converges fast once the bound is inactive.
      target = s.objective + settings.violation_tolerance;
      s = solve("polish", settings.step_iterations);
      if (result.interrupted) break;
    }
    if (s.feasible) {
      hi = std::min(s.objective, target);
      best.assign(values, values + n);
      if (!std::isfinite(lo)) step *= settings.step_growth;
    } else {
      lo = target;
      lo_carried = false;
    }
  }
  // The tangent predictor: the bound step of the bisection, each from the last feasible
  // point moved along the projected objective gradient so that V(T) falls by the step
  // to first order; the step grows on success (at most to a fraction of the decrease
  // left to the optimum estimated from the projected gradients, and below half of the
  // gap to a bound that failed) and halves on failure. Stops on the certificate
  // (stationarity of the multipliers at an accepted point) or when a step of at most
  // TangentStepSettings::min_step fails.
  bool certified = false, tangent_bracketed = false;
  double stationarity = std::numeric_limits<double>::quiet_NaN();
  int estimates = 0, quasi_newton_steps = 0, newton_steps = 0, newton_products = 0;
  int certificates = 0;     // certificate estimates (their tolerances tried)
  int finish_accepted = 0;  // the SQP finish's steps kept
  int finish_qp_iterations = 0, finish_tried = 0;
  bool finish_stalled = false;  // stopped by TangentStepSettings::finish_max_rejections
  double certificate_tolerance = 0;  // > 0: certified by the certificate at this one
  std::string tangent_note;
  if (tangent) {
    const double objective_scale = spec.state(spec.objective_state).scale;
    MultiplierEstimate estimate;
    bool estimate_current = false;                // `estimate` is at `best`
    double previous_slope = 0, previous_hi = hi;  // at the last accepted point
    double taken = step;                          // the last step tried
    bool failed = false;                          // a step has failed
    double failed_step = 0;                       // the last that failed
    const double min_step = settings.tangent.min_step * objective_scale;
    // The constraint functions themselves, for the Gauss-Newton corrections.
    TranscriptionOptions probe_options;
    probe_options.constraint_functions = true;
    const Transcription probe = BuildTranscription(problem, map, layout, probe_options);
    NullSpaceSmoothingSettings correction;
    correction.active_tolerance = settings.tangent.multipliers.active_tolerance;
    ReducedLbfgs quasi_newton(settings.tangent.quasi_newton_memory);
    double radius = settings.tangent.newton_initial_radius;  // truncated Newton's
    bool newton_moved = false, newton_on_boundary = false;
    MultiplierEstimate newton_estimate;  // at `best`, no row dropped for its sign
    bool newton_estimate_current = false;
    // A step whose bound was not reached: the bound is a lower bracket, the next step
    // half as long (and the trust radius a quarter, if `shrink_radius`). Says whether
    // that was a step of at most min_step, which ends the stage bracketed.
    const auto fail_step = [&](bool shrink_radius) {
      lo = target;
      if (shrink_radius) radius *= 0.25;
      failed = true;
      failed_step = step;
      if (step <= min_step) return true;
      step *= 0.5;
      return false;
    };
    while (predictor && !result.interrupted &&
           static_cast<int>(result.steps.size()) < settings.max_steps) {
      std::copy(best.begin(), best.end(), values);
      if (!estimate_current) {
        try {
          estimate =
              EstimateMultipliersAt(problem, map, layout, settings.tangent.multipliers);
        } catch (const std::exception& e) {
          tangent_note = std::string("; multiplier estimate failed: ") + e.what();
          break;
        }
        ++estimates;
        estimate_current = true;
        stationarity = estimate.stationarity;
        if (settings.tangent.quasi_newton_memory > 0)
          quasi_newton.Accept(ScaledColumnValues(estimate),
                              estimate.stationarity_residual);
        if (stationarity <= settings.tangent.stationarity_tolerance) {
          certified = true;
          break;
        }
        if ((estimates == 1 || failed) &&
            settings.tangent.certificate_max_active_tolerance >
                10 * settings.tangent.multipliers.active_tolerance * (1 - 1e-9)) {
          // From a decade above the step's tolerance: the step's estimate is the
          // certificate's first try, and it has just failed.
          MultiplierOptions options = settings.tangent.multipliers;
          options.active_tolerance =
              std::pow(10.0, std::log10(options.active_tolerance) + 1);
          options.max_active_tolerance =
              settings.tangent.certificate_max_active_tolerance;
          try {
            const MultiplierEstimate c =
                EstimateMultipliersAt(problem, map, layout, options);
            ++certificates;
            if (c.first_order_error() <= settings.tangent.stationarity_tolerance) {
              stationarity = c.first_order_error();
              certificate_tolerance = c.active_tolerance;
              certified = true;
              break;
            }
          } catch (const std::exception& e) {
            tangent_note = std::string("; the certificate failed: ") + e.what();
          }
        }
        const double slope = ProjectedGradientSquaredNorm(estimate);
        const double left =
            EstimatedDecreaseLeft(previous_hi - hi, previous_slope, slope);
        // The estimate assumes a quadratic about the minimum: used once a step has
        // failed (measured on HL-20: far from it |d|^2 does not fall with the gap, and
        // the estimate held every step to 1e-4 m/s).
        if (failed && left > 0) {
          step = std::min(step, settings.tangent.gap_fraction * left);
        } else if (failed && previous_slope > 0) {
          step = std::min(step, taken);  // |d| grew (the active set changed): no growth
        }
        previous_slope = slope;
        previous_hi = hi;
      }
      // A failed bound failed from another point: once within a tenth of the step that
      // failed there, it says nothing more (measured on HL-20: held below it, hi crept
      // up to it in ever smaller successful steps).
      if (std::isfinite(lo) && hi - lo <= 0.1 * failed_step)
        lo = -std::numeric_limits<double>::infinity();
      if (std::isfinite(lo) && lo < hi) step = std::min(step, 0.5 * (hi - lo));
      target = hi - step;
      taken = step;
      newton_moved = false;
      if (settings.tangent.newton_cg_iterations > 0) try {
          if (!newton_estimate_current) {
            // The whole active set's tangent space: a step on it moves no active row,
            // where the sign-dropped set let bounds the step pushed past be clipped (the
            // clipped step is off the tangent space: its violation was linear in it).
            MultiplierOptions all = settings.tangent.multipliers;
            all.drop_wrong_sign = false;
            newton_estimate = EstimateMultipliersAt(problem, map, layout, all);
            newton_estimate_current = true;
          }
          const TruncatedNewtonStep newton = TruncatedNewtonStepAt(
              probe, spec, newton_estimate, radius, settings.tangent.newton_cg_iterations,
              settings.tangent.newton_cg_tolerance);
          newton_products += newton.products;
          if (newton.model_change < 0) {
            step = taken = -newton.model_change * objective_scale;
            target = hi - step;
            MoveAlongStep(newton_estimate, newton.d, -step);
            newton_moved = true;
            newton_on_boundary = newton.on_boundary || newton.negative_curvature;
            ++newton_steps;
          }
        } catch (const std::exception& e) {
          // A Hessian product or estimate that could not be evaluated: the gradient step.
          std::copy(best.begin(), best.end(), values);
          newton_moved = false;
          tangent_note = std::string("; a truncated Newton step failed: ") + e.what();
        }
      if (!newton_moved) {
        QuasiNewtonMove quasi_newton_move;
        if (quasi_newton.pairs() > 0)
          quasi_newton_move = MoveAlongQuasiNewton(
              estimate, quasi_newton.Apply(estimate.stationarity_residual),
              objective_scale, step);
        if (quasi_newton_move.prediction.alpha > 0) {
          // The model's decrease is the step: a failure halves it from there.
          step = taken = quasi_newton_move.decrease;
          target = hi - step;
          ++quasi_newton_steps;
        } else {
          MoveAlongProjectedGradient(estimate, objective_scale, step);
        }
      }
      // Back toward the constraints by Gauss-Newton with V(T) held, then LM under the
      // bound only if that got close: from far away LM spends its whole iterations.
      const auto corrected_from = std::chrono::steady_clock::now();
      CorrectionOutcome c;
      try {
        if (settings.tangent.corrections > 0)
          c = CorrectOntoActiveConstraints(probe, spec, layout, correction,
                                           settings.tangent.corrections,
                                           settings.tangent.correction_backtracks);
      } catch (const std::exception& e) {
        // The predicted point cannot be evaluated (measured on HL-20: a Newton step
        // into a region where the Jacobian fails): a failed step, shorter next time,
        // without a corrector that could not start there.
        tangent_note = std::string("; a prediction could not be evaluated: ") + e.what();
        if (fail_step(true)) {
          tangent_bracketed = true;
          break;
        }
        continue;
      }
      if (!c.stopped_by.empty()) tangent_note = "; a correction failed: " + c.stopped_by;
      const double corrected_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - corrected_from)
              .count();
      HomotopyStep s = c.after > settings.tangent.corrector_start_violation
                           ? record(t, "tangent", 0, corrected_seconds, c.tried)
                           : solve_on(t, "tangent",
                                      settings.tangent.corrector_iterations > 0
                                          ? settings.tangent.corrector_iterations
                                          : settings.step_iterations,
                                      c.tried, corrected_seconds);
      if (result.interrupted) break;
      if (!s.feasible && s.objective < hi - 0.1 * settings.bracket &&
          s.cost < internal::kNearlyFeasibleCost) {
        target = s.objective + settings.violation_tolerance;  // as in the bisection
        s = solve("polish", settings.step_iterations);
        if (result.interrupted) break;
      }
      if (s.feasible) {
        hi = std::min(s.objective, target);
        best.assign(values, values + n);
        estimate_current = false;
        newton_estimate_current = false;
        if (hi <= lo) lo = -std::numeric_limits<double>::infinity();
        step *= settings.tangent.step_growth;
        if (newton_moved && newton_on_boundary) radius *= 2;
      } else if (fail_step(newton_moved)) {
        tangent_bracketed = true;
        break;
      }
    }
    // The SQP finish (TangentStepSettings::finish_steps).
    // A correction with V(T) held that does not reach the constraints is followed by
    // ones that let V(T) move (minimum norm): measured with the tangent-space Newton
    // step on HL-20 smoothed 6/24 from the predictor's 96.7670 m/s, 40 steps reached
    // 96.7539 with them, 96.7552 without, 96.7635 with V(T) never held
    // (docs/optimality-chain.md).
    NullSpaceSmoothingSettings released_correction = correction;
    released_correction.hold_objective = false;
    MultiplierOptions finish_options = CertificateMultiplierOptions();
    finish_options.max_active_tolerance =
        settings.tangent.certificate_max_active_tolerance;
    double delta = settings.tangent.finish_initial_delta;
    std::vector<double> qp_lambda;  // the last kept step's QP multipliers
    int rejections = 0;             // tries in a row not kept
    // The certificate is taken before each step and once after the last one.
    // kSqp with no steps allowed still takes the certificate of its first point.
    // A try not kept leaves the point and the multipliers as they were, so its
    // certificate, rows and Hessian serve the next try, which differs only in delta.
    MultiplierEstimate c;
    ActiveConstraints rows;
    Eigen::SparseMatrix<double> hessian;
    bool point_current = false, hessian_current = false;
    for (int k = 0; (settings.tangent.finish_steps > 0 || sqp_only) && !certified &&
                    !result.interrupted;
         ++k) {
      std::copy(best.begin(), best.end(), values);
      if (!point_current) try {
          c = EstimateMultipliersAt(problem, map, layout, finish_options);
          rows = ActiveConstraintsAt(probe, spec, *layout,
                                     settings.tangent.multipliers.active_tolerance);
          point_current = true;
          hessian_current = false;
          ++certificates;
        } catch (const std::exception& e) {
          tangent_note = std::string("; the finish's certificate failed: ") + e.what();
          break;
        }
      stationarity = c.first_order_error();
      if (stationarity <= settings.tangent.stationarity_tolerance) {
        certificate_tolerance = c.active_tolerance;
        certified = true;
        break;
      }
      if (k == settings.tangent.finish_steps) break;
      if (rejections >= settings.tangent.finish_max_rejections) {
        finish_stalled = true;
        break;
      }
      ++finish_tried;
      ++rejections;
      const auto from = std::chrono::steady_clock::now();
      SqpStep qp;
      CorrectionOutcome corrected;
      try {
        // The Hessian with the last QP's multipliers (SQP's own update), else the
        // certificate's: measured, 40 steps from 96.7670 reach 96.7496 with them and
        // 96.7512 with the certificate's at every step.
        const std::vector<double>& lambda =
            static_cast<int>(qp_lambda.size()) == rows.rows ? qp_lambda : c.row_lambda;
        if (!hessian_current) {
          hessian = LagrangianHessian(probe, rows, lambda);
          hessian_current = true;
        }
        std::vector<double> gradient(rows.columns.size(), 0.0);
        if (rows.objective_column >= 0)
          gradient[rows.objective_column] =
              rows.columns[rows.objective_column].scale / objective_scale;
        SqpStepSettings qp_settings;
        qp_settings.delta = delta;
        qp_settings.active_tolerance = settings.tangent.multipliers.active_tolerance;
        qp = SolveQpStep(rows, hessian, gradient, qp_settings);
        finish_qp_iterations += qp.iterations;
        if (!qp.converged || !(qp.model_change < 0)) {
          delta *= 10;  // a more convex model: a shorter step, a smaller QP
          continue;
        }
        MoveAlongStep(c, qp.d, qp.model_change * objective_scale);
        corrected = CorrectOntoActiveConstraints(probe, spec, layout, correction,
                                                 settings.tangent.corrections,
                                                 settings.tangent.correction_backtracks);
        if (corrected.after > 1e-9) {  // scaled: the measured rule
          const CorrectionOutcome released = CorrectOntoActiveConstraints(
              probe, spec, layout, released_correction, settings.tangent.corrections,
              settings.tangent.correction_backtracks);
          corrected.tried += released.tried;
          corrected.after = released.after;
        }
      } catch (const std::exception&) {
        // A point, Hessian or QP that cannot be evaluated: a shorter step.
        std::copy(best.begin(), best.end(), values);
        delta *= 10;
        continue;
      }
      target = objective() + settings.violation_tolerance;
      const HomotopyStep s = record(
          t, "finish", 0,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count(),
          corrected.tried);
      if (s.feasible && s.objective < hi) {
        // Trust-region rule on the ratio of the decrease to the model's.
        const double ratio = (hi - s.objective) / (-qp.model_change * objective_scale);
        if (ratio > 0.75) {
          delta = std::max(0.3 * delta, settings.tangent.finish_min_delta);
        } else if (ratio < 0.25) {
          delta *= 3;
        }
        hi = s.objective;
        best.assign(values, values + n);
        qp_lambda = qp.lambda;
        point_current = false;
        ++finish_accepted;
        rejections = 0;
      } else {
        delta *= 10;
      }
    }
    // A finish that moved below the predictor's failed bound leaves no bracket: the
    // point is then neither certified nor bracketed (and says so).
    if (finish_accepted > 0 && !certified) tangent_bracketed = false;
  }
  std::copy(best.begin(), best.end(), values);
  target = hi + settings.violation_tolerance;  // the bound the returned point satisfies
  std::string smoothing_note;
  if (settings.smoothing_weight > 0 && !result.interrupted) {
    // Its own transcription: the homotopy's problem (and so its path) is the same with
    // or without the stage. The same layout, the same bound `target`.
    double weight = settings.smoothing_weight;
    TranscriptionOptions smoothing_options = options;
    smoothing_options.smoothing_weight = &weight;
    const Transcription smoothing =
        BuildTranscription(problem, map, layout, smoothing_options);
    for (bool first = true; !result.interrupted; first = false) {
      if (!first && weight < settings.smoothing_final_weight * (1 - 1e-9)) break;
      char stage[40];
      std::snprintf(stage, sizeof stage, "smooth %g", weight);
      solve_on(smoothing, stage, settings.smoothing_iterations);
      weight *= settings.smoothing_reduction;
    }
    if (!result.interrupted) {
      const HomotopyStep polished =
          solve("smooth-polish", settings.smoothing_polish_iterations);
      if (polished.feasible && !result.interrupted) {
        result.smoothed = true;
        best.assign(values, values + n);
        hi = std::min(hi, polished.objective);
      } else if (!result.interrupted) {
        const FeasibilityReport r = CheckFeasibility(t);
        char worst[300];
        std::snprintf(worst, sizeof worst,
                      " (defect %.2e, path %.2e, terminal %.2e, bound %.2e at %s, "
                      "objective bound %.2e)",
                      r.defect.value, r.path.value, r.terminal.value, r.bound.value,
                      r.bound.where.c_str(), r.objective_bound.value);
        smoothing_note = "; smoothed point not feasible after its polish" +
                         std::string(worst) + ", unsmoothed point kept";
      }
    }
    if (result.interrupted)
      smoothing_note = "; smoothing interrupted, unsmoothed point kept";
    std::copy(best.begin(), best.end(), values);
    target = hi + settings.violation_tolerance;
  }
  if (settings.null_space_smoothing.max_steps > 0 && !result.interrupted) {
    // Each step's polish is recorded as "smooth-polish" (the linear steps are in the
    // outcome).
    const NullSpaceSmoothingSettings& ns = settings.null_space_smoothing;
    auto polish = [&] {
      const HomotopyStep s = solve("smooth-polish", ns.polish_iterations);
      return s.feasible && !result.interrupted;
    };
    auto stop = [&] {
      return result.interrupted || (settings.stop_requested && settings.stop_requested());
    };
    try {
      result.null_space_smoothing =
          RunNullSpaceSmoothing(problem, map, layout, ns, polish, stop);
    } catch (const std::exception& e) {
      std::copy(best.begin(), best.end(), values);
      smoothing_note += std::string("; null-space smoothing failed: ") + e.what();
    }
    const NullSpaceSmoothingOutcome& o = result.null_space_smoothing;
    if (o.accepted > 0) {
      best.assign(values, values + n);
      hi = std::min(hi, objective());
    }
    std::copy(best.begin(), best.end(), values);
    if (!o.steps.empty()) {
      char note[200];
      std::snprintf(note, sizeof note,
                    "; null-space smoothing: %d of %d steps accepted, S %.4g -> %.4g "
                    "(-%.1f%%) with the bound held",
                    o.accepted, static_cast<int>(o.steps.size()), o.initial, o.final,
                    o.initial > 0 ? 100 * (1 - o.final / o.initial) : 0.0);
      smoothing_note += note;
      if (!o.stopped_by.empty())
        smoothing_note += " (stopped at " + o.stopped_by + ", last accepted point kept)";
    }
    target = hi + settings.violation_tolerance;
  }
  result.report = CheckFeasibility(t);
  result.feasible =
      result.report.feasible(settings.defect_tolerance, settings.violation_tolerance);
  result.objective = objective();
  result.lower_bracket = lo;
  result.lower_bracket_carried = lo_carried;
  const bool bracketed = std::isfinite(lo) && hi - lo <= settings.bracket;
  result.converged = result.feasible && !result.interrupted &&
                     (augmented_lagrangian ? al.converged && al_polished
                      : sqp_only           ? certified
                      : tangent            ? certified || tangent_bracketed
                                           : bracketed);
  char buffer[300];
  if (tangent) {
    const char* name = spec.state(spec.objective_state).name.c_str();
    if (sqp_only && certified) {
      std::snprintf(buffer, sizeof buffer,
                    "%s(T) stationary to %.2e (SQP from the first feasible point, %d "
                    "Gauss-Newton corrections): feasible at %.4f",
                    name, stationarity, result.corrections, hi);
    } else if (sqp_only) {
      std::snprintf(buffer, sizeof buffer,
                    "SQP stopped after %d steps (%d Gauss-Newton corrections), not "
                    "stationary: feasible at %.4f, first-order error %.2e",
                    finish_tried, result.corrections, hi, stationarity);
    } else if (certified) {
      std::snprintf(buffer, sizeof buffer,
                    "%s(T) stationary to %.2e (tangent predictor, %d multiplier "
                    "estimates, %d Gauss-Newton corrections): feasible at %.4f",
                    name, stationarity, estimates, result.corrections, hi);
    } else if (tangent_bracketed) {
      std::snprintf(buffer, sizeof buffer,
                    "%s(T) bracketed to %.3g by the tangent predictor (%d Gauss-Newton "
                    "corrections): feasible at %.4f, bound %.4f not reached; "
                    "stationarity %.2e there",
                    name, hi - lo, result.corrections, hi, lo, stationarity);
    } else {
      std::snprintf(buffer, sizeof buffer,
                    "tangent predictor stopped after %d steps (%d Gauss-Newton "
                    "corrections), neither stationary nor bracketed: feasible at %.4f, "
                    "stationarity %.2e",
                    static_cast<int>(result.steps.size()), result.corrections, hi,
                    stationarity);
    }
    buffer[sizeof buffer - 1] = 0;
    if (certificate_tolerance > 0) {
      char ct[120];
      std::snprintf(ct, sizeof ct,
                    "; first-order error by the certificate (%d of its estimates), "
                    "active rows within %.0e of a bound",
                    certificates, certificate_tolerance);
      tangent_note += ct;
    }
    if (predictor && settings.tangent.newton_cg_iterations > 0) {
      char nt[100];
      std::snprintf(nt, sizeof nt,
                    "; %d truncated Newton steps of %d (%d Hessian products)",
                    newton_steps, static_cast<int>(result.steps.size()), newton_products);
      tangent_note += nt;
    }
    if (settings.tangent.finish_steps > 0 || sqp_only) {
      char fn[160];
      std::snprintf(fn, sizeof fn,
                    "; SQP %s: %d of %d steps kept (%d active-set QP iterations)%s",
                    sqp_only ? "steps" : "finish", finish_accepted, finish_tried,
                    finish_qp_iterations,
                    finish_stalled ? ", stopped after tries in a row not kept" : "");
      tangent_note += fn;
    }
    if (predictor && settings.tangent.quasi_newton_memory > 0) {
      char qn[80];
      std::snprintf(qn, sizeof qn, "; %d quasi-Newton steps of %d", quasi_newton_steps,
                    static_cast<int>(result.steps.size()));
      tangent_note += qn;
    }
    result.message = std::string(buffer) + tangent_note;
  } else if (augmented_lagrangian) {
    const char* name = spec.state(spec.objective_state).name.c_str();
    if (result.converged) {
      std::snprintf(buffer, sizeof buffer,
                    "%s(T) stationary under the augmented Lagrangian (%d outer "
                    "iterations): feasible at %.4f after the polish",
                    name, al.outer_iterations, result.objective);
    } else {
      std::snprintf(buffer, sizeof buffer,
                    "augmented Lagrangian %s after %d outer iterations%s; %s(T) %.4f",
                    al.converged ? "converged" : "did not converge", al.outer_iterations,
                    al_polished ? ""
                                : ", its point not feasible after the polish (kept "
                                  "the first feasible point)",
                    name, result.objective);
    }
  } else if (result.converged) {
    // "not reached": a step that did not converge within its iterations counts as
    // infeasible, so this brackets what the homotopy reached, not a certified optimum.
    const std::string on = lo_carried && !settings.known_unreached_on.empty()
                               ? " on " + settings.known_unreached_on
                               : "";
    std::snprintf(buffer, sizeof buffer,
                  "%s(T) bracketed to %.3g: feasible at %.4f, bound %.4f not reached%s",
                  spec.state(spec.objective_state).name.c_str(), hi - lo,
                  result.objective, lo, on.c_str());
  } else {
    std::snprintf(buffer, sizeof buffer,
                  "homotopy stopped after %d steps without bracketing %s to %.3g",
                  static_cast<int>(result.steps.size()),
                  spec.state(spec.objective_state).name.c_str(), settings.bracket);
  }
  if (!tangent) result.message = buffer;
  if (result.smoothed) {
    std::snprintf(buffer, sizeof buffer, "; smoothed (weight %g) with the bound held",
                  settings.smoothing_weight);
    result.message += buffer;
  }
  result.message += smoothing_note;
  if (!started_from.empty()) {
    result.message +=
        "; first stage stalled from the guess, restarted from " + started_from;
  }
  result.started_from = started_from;
  return result;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_HOMOTOPY_H_
