// The homotopy's smoothing stage (HomotopySettings::smoothing_weight) on a problem with
// a whole family of feasible optima: it picks the smooth member, still feasible, with
// the objective bound held.
#include "src/solve/homotopy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "src/check/jacobian_structure.h"
#include "src/check/multipliers.h"
#include "src/check/smoothness.h"
#include "src/solve/ipopt_solver.h"
#include "src/transcription/scheme.h"

namespace ttc {
namespace {

// Double integrator x'' = u on [0, 1], x(0) = v(0) = 0, v(1) = 0, x(1) >= 1, minimize
// x(1): every u with integral 0 and first moment -1 is optimal (x(1) = 1). Among them
// the one with the smallest second differences of u is the linear u = 6 - 12 t
// (x = 3t^2 - 2t^3), the one the smoothing stage should approach.
class DoubleIntegrator {
 public:
  DoubleIntegrator() {
    spec_.name = "double integrator";
    spec_.groups = {{"motion", {{"x", {-10, 10}, 1.0}, {"v", {-10, 10}, 1.0}}}};
    spec_.controls = {{"u", {-20, 20}, 1.0}};
    spec_.terminal_constraints = {{"x_end", {1.0, kUnbounded}, 1.0}};
    spec_.initial_conditions = {{0, 0.0}, {1, 0.0}};
    spec_.final_conditions = {{1, 0.0}};
    spec_.final_time = {"T", {1.0, 1.0}, 1.0};
    spec_.objective_state = 0;
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T&, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0];
  }
  template <typename T>
  void PathConstraints(const T*, const T*, const T&, T*) const {}
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    g[0] = x[0];
  }

 private:
  ProblemSpec spec_;
};

double SmoothControl(double t) { return 6 - 12 * t; }

// The smooth optimum's states, and its control with a chatter of `amplitude` that
// alternates at the control points: far from feasible, and a feasible point near it
// chatters too.
void FillChatteringGuess(double amplitude, VariableLayout* layout) {
  *layout->final_time() = 1.0;
  for (int n = 0; n < layout->grid(0).num_nodes(); ++n) {
    const double t = layout->grid(0).node_tau[n];
    layout->state(0, n)[0] = 3 * t * t - 2 * t * t * t;
    layout->state(0, n)[1] = 6 * t - 6 * t * t;
  }
  for (int p = 0; p < layout->num_control_points(); ++p) {
    const double t = layout->control_grid().control_tau[p];
    layout->control(p)[0] = SmoothControl(t) + (p % 2 == 0 ? amplitude : -amplitude);
  }
}

// The double integrator on 8 segments from the chattering guess (amplitude 3).
struct ChatteringStart {
  DoubleIntegrator problem;
  std::unique_ptr<VariableLayout> layout =
      MakeLayout(problem.spec(), StandardScheme(1, 8));
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  ChatteringStart() {
    FillChatteringGuess(3.0, layout.get());
    ApplyBoundaryConditions(problem.spec(), layout.get());
  }
};

struct SmoothingRun {
  HomotopyResult result;
  double control_variation = 0;
  double worst_from_linear = 0;  // max |u - (6 - 12 t)| over the control points
};

SmoothingRun Solve(double smoothing_weight,
                   const NullSpaceSmoothingSettings& null_space = {}) {
  ChatteringStart start;
  const DoubleIntegrator& problem = start.problem;
  VariableLayout* const layout = start.layout.get();
  const CrossGridMap* const map = start.map.get();
  HomotopySettings settings;
  settings.smoothing_weight = smoothing_weight;
  settings.null_space_smoothing = null_space;
  SmoothingRun run;
  run.result = RunHomotopy(problem, *map, layout, settings, nullptr);
  for (const QuantityVariation& v : TotalVariations(problem.spec(), *layout)) {
    if (v.name == "u") run.control_variation = v.total;
  }
  for (int p = 0; p < layout->num_control_points(); ++p) {
    const double t = layout->control_grid().control_tau[p];
    run.worst_from_linear = std::max(run.worst_from_linear,
                                     std::abs(layout->control(p)[0] - SmoothControl(t)));
  }
  // Feasible by a transcription built afresh, not only by the homotopy's own report.
  double bound = run.result.objective + settings.violation_tolerance;
  TranscriptionOptions options;
  options.objective_upper_bound = &bound;
  const Transcription t = BuildTranscription(problem, *map, layout, options);
  EXPECT_TRUE(CheckFeasibility(t).feasible_under_bound(settings.defect_tolerance,
                                                       settings.violation_tolerance));
  std::cout << "weight " << smoothing_weight << ": " << run.result.message << "\n  x(1) "
            << run.result.objective << ", total variation of u " << run.control_variation
            << ", largest |u - (6 - 12 t)| " << run.worst_from_linear << "\n";
  for (const SmoothingStepRecord& r : run.result.null_space_smoothing.steps) {
    std::cout << "  null-space step: mu " << r.damping << ", S " << r.before << " -> "
              << r.predicted << " (linear) -> " << r.after << ", held to "
              << r.linear_residual << ", " << r.active_rows << " active rows"
              << (r.accepted ? ", accepted" : ", rejected") << "\n";
  }
  return run;
}

TEST(Homotopy, SmoothingPicksTheSmoothOptimumAndStaysFeasible) {
  const SmoothingRun plain = Solve(0.0);
  const SmoothingRun smooth = Solve(1e-2);
  ASSERT_TRUE(plain.result.feasible) << plain.result.message;
  ASSERT_TRUE(smooth.result.feasible) << smooth.result.message;
  EXPECT_FALSE(plain.result.smoothed);
  EXPECT_TRUE(smooth.result.smoothed) << smooth.result.message;
  EXPECT_NE(smooth.result.message.find("smoothed (weight 0.01)"), std::string::npos);
  // Both at the optimum x(1) = 1; the smoothing stage held the bound it started from.
  EXPECT_NEAR(plain.result.objective, 1.0, 0.1);
  EXPECT_LE(smooth.result.objective, plain.result.objective + 1e-6);
  // Without the stage the feasible point keeps the guess's chatter; with it the control
  // is the linear one: total variation 12 (6 down to -6), not more.
  EXPECT_GT(plain.control_variation, 30.0);
  EXPECT_GT(plain.worst_from_linear, 1.0);
  EXPECT_LT(smooth.control_variation, 12.5);
  EXPECT_LT(smooth.worst_from_linear, 0.2);
  // The smoothing steps (weights 0.01, 0.001, 1e-4) and the polish are recorded after
  // the homotopy's.
  const std::vector<HomotopyStep>& steps = smooth.result.steps;
  ASSERT_GE(steps.size(), 5u);
  EXPECT_EQ(steps[steps.size() - 4].stage, "smooth 0.01");
  EXPECT_EQ(steps[steps.size() - 2].stage, "smooth 0.0001");
  EXPECT_GT(steps[steps.size() - 4].smoothing_cost, 0.0);
  EXPECT_EQ(steps.back().stage, "smooth-polish");
  EXPECT_EQ(steps.back().smoothing_cost, 0.0);
}

// The null-space stage (src/solve/smoothing_step.h) on the same family: it reaches the
// smooth optimum by steps that keep the point feasible, the bound held.
TEST(Homotopy, NullSpaceSmoothingReachesTheSmoothOptimumWithEveryStepFeasible) {
  const SmoothingRun plain = Solve(0.0);
  NullSpaceSmoothingSettings ns;
  ns.max_steps = 6;
  ns.quantities = {"u"};
  // The toy's constraints are linear: no trust region is needed, and a small damping
  // lets the smooth (long-wavelength) modes of u converge in a few steps.
  ns.initial_damping = 1e-3;
  const SmoothingRun smooth = Solve(0.0, ns);
  ASSERT_TRUE(smooth.result.feasible) << smooth.result.message;
  const NullSpaceSmoothingOutcome& o = smooth.result.null_space_smoothing;
  ASSERT_EQ(o.steps.size(), 6u);
  EXPECT_GE(o.accepted, 1);
  EXPECT_NE(smooth.result.message.find("null-space smoothing"), std::string::npos);
  EXPECT_LE(smooth.result.objective, plain.result.objective + 1e-6);
  EXPECT_GT(plain.control_variation, 30.0);
  EXPECT_LT(smooth.control_variation, 12.5);
  EXPECT_LT(smooth.worst_from_linear, 0.05);
  EXPECT_LT(o.final, 1e-6 * o.initial);
  for (const SmoothingStepRecord& r : o.steps) {
    // The linearized active rows (defects, x(1) >= 1, the bound on x(1)) are held.
    EXPECT_LT(r.linear_residual, 1e-9);
    EXPECT_LE(r.predicted, r.before);
    // Linear constraints: the step lands feasible to the bound tolerance.
    EXPECT_LT(r.max_defect, 1e-6);
    if (r.accepted) {
      EXPECT_TRUE(r.feasible);
      EXPECT_LT(r.after, r.before);
    }
  }
  // Each polish after a step: the dynamics and constraints are linear, so the step
  // itself lands on a feasible point and the polish has nothing to do.
  int polishes = 0;
  for (const HomotopyStep& s : smooth.result.steps) {
    if (s.stage != "smooth-polish") continue;
    ++polishes;
    EXPECT_TRUE(s.feasible);
    EXPECT_LE(s.iterations, 1);
  }
  EXPECT_EQ(polishes, 6);
}

// Minimum energy, E' = u^2, of x'' = u on [0, 1] from rest to x(1) = 1 (a terminal
// equality) at rest, with the path constraint v <= 1.4: the unconstrained optimum
// u = 6 - 12 t (E(1) = 12) has v = 6 t (1 - t) up to 1.5, so the constraint is active
// in the middle and the optimum lies above 12. A convex problem: the bound bisection
// converges to it when given a tight bracket and the iterations.
class MinimumEnergy {
 public:
  explicit MinimumEnergy(double v_max = 1.4) {
    spec_.name = "minimum energy";
    spec_.groups = {
        {"motion",
         {{"x", {-10, 10}, 1.0}, {"v", {-10, 10}, 1.0}, {"E", {0, 100}, 10.0}}}};
    spec_.controls = {{"u", {-20, 20}, 1.0}};
    spec_.path_constraints = {{"v_max", {-kUnbounded, v_max}, 1.0}};
    spec_.terminal_constraints = {{"x_end", {1.0, 1.0}, 1.0}};
    spec_.initial_conditions = {{0, 0.0}, {1, 0.0}, {2, 0.0}};
    spec_.final_conditions = {{1, 0.0}};
    spec_.final_time = {"T", {1.0, 1.0}, 1.0};
    spec_.objective_state = 2;
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T&, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0];
    xdot[2] = u[0] * u[0];
  }
  template <typename T>
  void PathConstraints(const T* x, const T*, const T&, T* g) const {
    g[0] = x[1];
  }
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    g[0] = x[0];
  }

 private:
  ProblemSpec spec_;
};

struct EnergyRun {
  HomotopyResult result;
  bool feasible_afresh = false;
};

// The unconstrained optimum, which violates the path constraint; E from a cruder u.
void FillEnergyGuess(const MinimumEnergy& problem, VariableLayout* layout) {
  *layout->final_time() = 1.0;
  for (int n = 0; n < layout->grid(0).num_nodes(); ++n) {
    const double t = layout->grid(0).node_tau[n];
    layout->state(0, n)[0] = 3 * t * t - 2 * t * t * t;
    layout->state(0, n)[1] = 6 * t - 6 * t * t;
    layout->state(0, n)[2] = 20 * t;
  }
  for (int p = 0; p < layout->num_control_points(); ++p) {
    layout->control(p)[0] = 6 - 12 * layout->control_grid().control_tau[p];
  }
  ApplyBoundaryConditions(problem.spec(), layout);
}

// The energy problem's guess on the 8-segment standard mesh, with its map.
struct EnergyStart {
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
};
EnergyStart EnergyGuess(const MinimumEnergy& problem) {
  EnergyStart s{MakeLayout(problem.spec(), StandardScheme(1, 8)), nullptr};
  s.map = MakeCrossGridMap(*s.layout);
  FillEnergyGuess(problem, s.layout.get());
  return s;
}

// The point the layout holds, feasible by a transcription built afresh under the bound
// the result reached.
bool FeasibleAfresh(const MinimumEnergy& problem, const CrossGridMap& map,
                    VariableLayout* layout, const HomotopyResult& result,
                    const HomotopySettings& settings) {
  double bound = result.objective + settings.violation_tolerance;
  TranscriptionOptions options;
  options.objective_upper_bound = &bound;
  const Transcription t = BuildTranscription(problem, map, layout, options);
  return CheckFeasibility(t).feasible_under_bound(settings.defect_tolerance,
                                                  settings.violation_tolerance);
}

EnergyRun SolveEnergy(const HomotopySettings& settings) {
  const MinimumEnergy problem;
  EnergyStart start = EnergyGuess(problem);
  EnergyRun run;
  run.result = RunHomotopy(problem, *start.map, start.layout.get(), settings, nullptr);
  run.feasible_afresh =
      FeasibleAfresh(problem, *start.map, start.layout.get(), run.result, settings);
  std::cout << run.result.message << "\n  E(1) " << run.result.objective << " in "
            << run.result.solver_iterations << " iterations\n";
  return run;
}

// The bisection run to a tight bracket (the reference optimum) and with the default
// bracket 0.1: solved once, shared by the objective-step tests that compare with them.
const EnergyRun& ReferenceRun() {
  static const EnergyRun run = [] {
    HomotopySettings settings;
    settings.bracket = 1e-5;
    settings.max_steps = 100;
    settings.step_iterations = 2000;
    return SolveEnergy(settings);
  }();
  return run;
}

const EnergyRun& DefaultBisectionRun() {
  static const EnergyRun run = SolveEnergy(HomotopySettings{});
  return run;
}

// A run feasible afresh, converged on the certificate ("stationary to"), at the
// reference optimum to 1e-4 relative.
void ExpectCertifiedAtTheReference(const EnergyRun& run) {
  const EnergyRun& reference = ReferenceRun();
  ASSERT_TRUE(reference.result.converged) << reference.result.message;
  ASSERT_TRUE(run.feasible_afresh) << run.result.message;
  EXPECT_TRUE(run.result.converged) << run.result.message;
  EXPECT_NE(run.result.message.find("stationary to"), std::string::npos)
      << run.result.message;
  EXPECT_NEAR(run.result.objective, reference.result.objective,
              1e-4 * reference.result.objective);
}

// A first stage cut short just before feasibility (cost below
// kNearlyFeasibleFirstStageCost, tolerances not yet met; here by an iteration budget of
// K) is polished once from where it stopped, and
// the polish reaches feasibility; a first stage that stops far from it is not polished.
TEST(Homotopy, FirstStageStoppedCloseToFeasibilityIsPolished) {
  int polished = 0, far = 0;
  for (int k = 1; k <= 12; ++k) {
    HomotopySettings settings;
    settings.feasibility_iterations = k;
    settings.max_steps = 2;  // the first stage and its polish, no bound step
    const MinimumEnergy problem;
    auto layout = MakeLayout(problem.spec(), StandardScheme(1, 8));
    auto map = MakeCrossGridMap(*layout);
    FillEnergyGuess(problem, layout.get());
    const HomotopyResult r = RunHomotopy(problem, *map, layout.get(), settings, nullptr);
    ASSERT_FALSE(r.steps.empty());
    const HomotopyStep& first = r.steps[0];
    ASSERT_EQ(first.stage, "feasibility");
    if (first.feasible) continue;
    if (first.cost < internal::kNearlyFeasibleFirstStageCost) {
      ++polished;
      ASSERT_GE(r.steps.size(), 2u) << "K = " << k;
      EXPECT_EQ(r.steps[1].stage, "polish") << "K = " << k;
      EXPECT_TRUE(r.steps[1].feasible) << "K = " << k << ", cost " << first.cost;
      EXPECT_TRUE(r.feasible) << "K = " << k;
    } else {
      ++far;
      EXPECT_EQ(r.steps.size(), 1u)
          << "K = " << k << ": polished from cost " << first.cost;
      EXPECT_FALSE(r.feasible) << "K = " << k;
    }
  }
  EXPECT_GT(polished, 0) << "no budget stopped the first stage just short of feasibility";
  EXPECT_GT(far, 0) << "no budget stopped the first stage far from feasibility";
}

// A re-solve from the homotopy's own point with the bound it did not reach carried
// (what the mesh refinement's smoothing pass does) takes no bound step: the bracket is
// already closed, so it is converged at the same V, and the null-space smoothing that
// follows holds that bound.
TEST(Homotopy, KnownUnreachedBoundClosesTheBracketWithoutBoundSteps) {
  ChatteringStart start;
  const DoubleIntegrator& problem = start.problem;
  VariableLayout* const layout = start.layout.get();
  const CrossGridMap* const map = start.map.get();
  HomotopySettings settings;
  const HomotopyResult first = RunHomotopy(problem, *map, layout, settings, nullptr);
  ASSERT_TRUE(first.converged) << first.message;
  ASSERT_TRUE(std::isfinite(first.lower_bracket));
  ASSERT_GE(first.steps.size(), 2u);  // the first stage and a bound step

  settings.known_unreached_bound = first.lower_bracket;
  settings.null_space_smoothing.max_steps = 2;
  settings.null_space_smoothing.quantities = {"u"};
  const HomotopyResult again = RunHomotopy(problem, *map, layout, settings, nullptr);
  EXPECT_TRUE(again.converged) << again.message;
  EXPECT_TRUE(again.feasible);
  EXPECT_EQ(again.lower_bracket, first.lower_bracket);
  for (const HomotopyStep& s : again.steps) EXPECT_NE(s.stage, "bound");
  EXPECT_EQ(again.null_space_smoothing.steps.size(), 2u);
  EXPECT_LE(again.objective, first.objective + settings.violation_tolerance);

  // Without it the same start brackets again, by bound steps.
  settings.known_unreached_bound = -std::numeric_limits<double>::infinity();
  const HomotopyResult fresh = RunHomotopy(problem, *map, layout, settings, nullptr);
  int bound_steps = 0;
  for (const HomotopyStep& s : fresh.steps) bound_steps += s.stage == "bound";
  EXPECT_GT(bound_steps, 0);
}

// A bound carried from another mesh (known_unreached_on) closes the bracket only when
// the first stage ends within a tenth of the bracket above the objective that mesh
// reached; the message names that mesh. Above it, the bisection brackets on its own.
TEST(Homotopy, CarriedBoundOfAnotherMeshNeedsTheFirstStageNearItsObjective) {
  ChatteringStart start;
  VariableLayout* const layout = start.layout.get();
  const std::vector<double> from(layout->state(0, 0),
                                 layout->state(0, 0) + layout->num_parameters());
  auto run = [&](const HomotopySettings& s) {
    return RunHomotopy(start.problem, *start.map, layout, s, nullptr);
  };
  HomotopySettings settings;
  const HomotopyResult first = run(settings);
  ASSERT_TRUE(first.converged) << first.message;
  ASSERT_TRUE(std::isfinite(first.lower_bracket));

  settings.known_unreached_bound = first.lower_bracket;
  settings.known_unreached_on = "1/8";
  settings.known_reached_objective = first.objective;
  const HomotopyResult near = run(settings);
  EXPECT_TRUE(near.converged) << near.message;
  EXPECT_EQ(near.lower_bracket, first.lower_bracket);
  for (const HomotopyStep& s : near.steps) EXPECT_NE(s.stage, "bound");
  EXPECT_NE(near.message.find("not reached on 1/8"), std::string::npos) << near.message;

  // The other mesh reached lower than this first stage ends: the bound is not used.
  std::copy(from.begin(), from.end(), layout->state(0, 0));
  settings.known_reached_objective = first.objective - settings.bracket;
  const HomotopyResult far = run(settings);
  ASSERT_FALSE(far.steps.empty());
  ASSERT_GT(far.steps[0].objective,
            settings.known_reached_objective + 0.1 * settings.bracket);  // the case
  int bound_steps = 0;
  for (const HomotopyStep& s : far.steps) bound_steps += s.stage == "bound";
  EXPECT_GT(bound_steps, 0);
  EXPECT_EQ(far.message.find("not reached on"), std::string::npos) << far.message;
}

TEST(Homotopy, AugmentedLagrangianReachesTheOptimumTheBisectionStopsShortOf) {
  const EnergyRun& reference = ReferenceRun();
  const EnergyRun& bisection = DefaultBisectionRun();
  HomotopySettings al_settings;
  al_settings.objective_step = ObjectiveStepKind::kAugmentedLagrangian;
  const EnergyRun al = SolveEnergy(al_settings);
  for (const HomotopyStep& s : al.result.steps)
    std::cout << s.stage << " it " << s.iterations << " E " << s.objective << " defect "
              << s.max_scaled_defect << " path " << s.max_path_violation << " feasible "
              << s.feasible << "\n";
  ASSERT_TRUE(reference.feasible_afresh) << reference.result.message;
  ASSERT_TRUE(reference.result.converged) << reference.result.message;
  // Above the unconstrained optimum: the path constraint is active.
  EXPECT_GT(reference.result.objective, 12.05);

  ASSERT_TRUE(bisection.feasible_afresh) << bisection.result.message;
  ASSERT_TRUE(al.feasible_afresh) << al.result.message;
  EXPECT_TRUE(al.result.converged) << al.result.message;
  EXPECT_NE(al.result.message.find("stationary under the augmented Lagrangian"),
            std::string::npos);
  const double optimum = reference.result.objective;
  // The default bisection stops within its bracket, short of the optimum; the
  // augmented Lagrangian reaches it to 1e-4 (relative), in fewer iterations.
  EXPECT_GT(bisection.result.objective, optimum + 1e-3);
  EXPECT_NEAR(al.result.objective, optimum, 1e-4 * optimum);
  EXPECT_LT(al.result.solver_iterations, bisection.result.solver_iterations);
}

// A first stage under HomotopySettings::first_stage_bound: from a feasible point at the
// optimum the bounded first stage stays at or below the bound; a bound below the
// optimum cannot be met, so the first stage is solved again from the start without it.
TEST(Homotopy, FirstStageBoundHoldsTheObjectiveOrIsDroppedWhenUnreachable) {
  const MinimumEnergy problem;
  auto layout = MakeLayout(problem.spec(), StandardScheme(1, 8));
  auto map = MakeCrossGridMap(*layout);
  FillEnergyGuess(problem, layout.get());
  const HomotopyResult solved = RunHomotopy(problem, *map, layout.get(), {}, nullptr);
  ASSERT_TRUE(solved.feasible) << solved.message;
  const VariableLayout at_optimum = *layout;

  HomotopySettings held;
  held.max_steps = 1;
  held.first_stage_bound = solved.objective + held.violation_tolerance;
  const HomotopyResult bounded = RunHomotopy(problem, *map, layout.get(), held, nullptr);
  ASSERT_EQ(bounded.steps.size(), 1u);
  EXPECT_EQ(bounded.steps[0].target, held.first_stage_bound);
  EXPECT_TRUE(bounded.steps[0].feasible);
  EXPECT_LE(bounded.objective, held.first_stage_bound + held.violation_tolerance);

  *layout = at_optimum;
  HomotopySettings unreachable = held;
  unreachable.first_stage_bound = solved.objective - 1.0;  // below the optimum 12.1956
  const HomotopyResult dropped =
      RunHomotopy(problem, *map, layout.get(), unreachable, nullptr);
  ASSERT_EQ(dropped.steps.size(), 2u);
  EXPECT_EQ(dropped.steps[0].target, unreachable.first_stage_bound);
  EXPECT_FALSE(dropped.steps[0].feasible);
  EXPECT_EQ(dropped.steps[1].stage, "feasibility");
  EXPECT_TRUE(std::isinf(dropped.steps[1].target));
  EXPECT_TRUE(dropped.steps[1].feasible);
  EXPECT_TRUE(dropped.feasible);
}

// The energy problem on 8 segments, from its guess to its first feasible point (a
// homotopy of one stage): the start of the tests that need a feasible, non-optimal point.
struct FeasibleEnergyStart {
  MinimumEnergy problem;
  std::unique_ptr<VariableLayout> layout =
      MakeLayout(problem.spec(), StandardScheme(1, 8));
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  HomotopyResult first;
  FeasibleEnergyStart() {
    FillEnergyGuess(problem, layout.get());
    HomotopySettings feasibility_only;
    feasibility_only.max_steps = 1;
    first = RunHomotopy(problem, *map, layout.get(), feasibility_only, nullptr);
  }
};

// Gauss-Newton corrections (src/solve/smoothing_step.h) from a feasible point moved off
// the constraints: the violation falls below the homotopy's tolerances in a few
// corrections, faster than linearly (a Newton projection), and no correction that
// raised it was kept.
TEST(Homotopy, GaussNewtonCorrectionsProjectAMovedPointBackQuadratically) {
  FeasibleEnergyStart start;
  const MinimumEnergy& problem = start.problem;
  auto& layout = start.layout;
  auto& map = start.map;
  ASSERT_TRUE(start.first.feasible) << start.first.message;
  for (int p = 0; p < layout->num_control_points(); ++p)
    layout->control(p)[0] += 0.05 * std::sin(3.0 * p);
  for (int n = 1; n + 1 < layout->grid(0).num_nodes(); ++n)
    layout->state(0, n)[0] += 0.01;

  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  const Transcription probe =
      BuildTranscription(problem, *map, layout.get(), probe_options);
  NullSpaceSmoothingSettings settings;
  settings.chord_rate = 0;           // full corrections only: each a Newton step...
  settings.converged_violation = 0;  // ... down to the rounding floor
  std::vector<double> violations = {ActiveViolation(probe, problem.spec(), *layout)};
  for (int k = 0; k < 6; ++k) {
    const CorrectionOutcome c =
        CorrectOntoActiveConstraints(probe, problem.spec(), layout.get(), settings, 1, 0);
    EXPECT_TRUE(c.stopped_by.empty()) << c.stopped_by;
    EXPECT_LE(c.after, c.before);
    violations.push_back(c.after);
    std::cout << "correction " << k + 1 << ": violation " << c.after << "\n";
  }
  EXPECT_GT(violations[0], 1e-3);  // a real move off the constraints
  EXPECT_LT(violations.back(), 1e-9);
  // Faster than linear: the second correction gains more, in ratio, than the first.
  ASSERT_GT(violations[1], 0.0);
  EXPECT_LT(violations[2] / violations[1], violations[1] / violations[0]);
}

// Chord corrections (the factorization of a full correction reused with new residuals)
// reach the same tolerance from the same moved point with fewer factorizations than
// full corrections alone, and each one kept lowered the violation.
TEST(Homotopy, ChordCorrectionsReachTheToleranceWithFewerFactorizations) {
  FeasibleEnergyStart start;
  const MinimumEnergy& problem = start.problem;
  auto& layout = start.layout;
  ASSERT_TRUE(start.first.feasible) << start.first.message;
  for (int p = 0; p < layout->num_control_points(); ++p)
    layout->control(p)[0] += 0.05 * std::sin(3.0 * p);
  for (int n = 1; n + 1 < layout->grid(0).num_nodes(); ++n)
    layout->state(0, n)[0] += 0.01;
  const std::vector<double> moved(layout->state(0, 0),
                                  layout->state(0, 0) + layout->num_parameters());

  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  const Transcription probe =
      BuildTranscription(problem, *start.map, layout.get(), probe_options);
  NullSpaceSmoothingSettings full;
  full.chord_rate = 0;
  const CorrectionOutcome newton =
      CorrectOntoActiveConstraints(probe, problem.spec(), layout.get(), full, 10, 0);
  std::copy(moved.begin(), moved.end(), layout->state(0, 0));
  const CorrectionOutcome chord = CorrectOntoActiveConstraints(
      probe, problem.spec(), layout.get(), NullSpaceSmoothingSettings{}, 10, 0);
  std::cout << "full: " << newton.factorizations << " factorizations, violation "
            << newton.after << "; chord: " << chord.factorizations << " factorizations, "
            << chord.chord_kept << " chord corrections kept, violation " << chord.after
            << "\n";
  EXPECT_GT(chord.before, 1e-3);
  EXPECT_LT(newton.after, 1e-9);
  EXPECT_LT(chord.after, 1e-9);
  EXPECT_EQ(newton.chord_kept, 0);
  EXPECT_GT(chord.chord_kept, 0);
  EXPECT_LT(chord.factorizations, newton.factorizations);
  EXPECT_EQ(chord.after, ActiveViolation(probe, problem.spec(), *layout));
}

}  // namespace
}  // namespace ttc

namespace ttc {
namespace {

void PrintSteps(const HomotopyResult& r) {
  for (const HomotopyStep& s : r.steps)
    std::cout << s.stage << " it " << s.iterations << " target " << s.target << " E "
              << s.objective << " feasible " << s.feasible << "\n";
  std::cout << r.message << "\n";
}

TEST(Homotopy, TangentPredictorReachesTheOptimumInFewerIterationsThanTheBisection) {
  const EnergyRun& reference = ReferenceRun();
  const EnergyRun& bisection = DefaultBisectionRun();
  HomotopySettings tangent_settings;
  tangent_settings.objective_step = ObjectiveStepKind::kTangentPredictor;
  tangent_settings.max_steps = 100;  // as the reference: small steps near the optimum
  const EnergyRun tangent = SolveEnergy(tangent_settings);
  PrintSteps(tangent.result);
  ASSERT_TRUE(reference.feasible_afresh) << reference.result.message;
  ASSERT_TRUE(reference.result.converged) << reference.result.message;
  ASSERT_TRUE(bisection.feasible_afresh) << bisection.result.message;
  ASSERT_TRUE(tangent.feasible_afresh) << tangent.result.message;
  EXPECT_TRUE(tangent.result.converged) << tangent.result.message;
  const double optimum = reference.result.objective;
  EXPECT_GT(bisection.result.objective, optimum + 1e-3);
  EXPECT_NEAR(tangent.result.objective, optimum, 1e-4 * optimum);
  EXPECT_LT(tangent.result.solver_iterations, bisection.result.solver_iterations);
}

// A step that is not feasible says which row kept it so (the progress line prints it):
// the bisection on the energy problem brackets, so some of its bound steps fail.
TEST(Homotopy, AStepThatIsNotFeasibleNamesItsWorstRow) {
  const EnergyRun& bisection = DefaultBisectionRun();
  int failed = 0;
  for (const HomotopyStep& s : bisection.result.steps) {
    EXPECT_EQ(s.feasible, s.worst.empty()) << s.stage << ": " << s.worst;
    if (s.feasible) continue;
    ++failed;
    std::printf("step %d (%s, bound %.6f): %s\n", s.step, s.stage.c_str(), s.target,
                s.worst.c_str());
    EXPECT_NE(s.worst.find(" at "), std::string::npos) << s.worst;
  }
  EXPECT_GT(failed, 0);
}

// The second-order steps (truncated Newton on the tangent space, and the limited-memory
// BFGS model) reach the same optimum as the reference, feasible, in fewer homotopy
// steps and Levenberg-Marquardt iterations than the projected gradient alone
// (measured: truncated Newton 13 steps and 45 iterations, BFGS 19 and 308, the
// gradient 1,174 iterations).
TEST(Homotopy, SecondOrderTangentStepsReachTheOptimumInFewerSteps) {
  const EnergyRun& reference = ReferenceRun();
  ASSERT_TRUE(reference.result.converged) << reference.result.message;
  HomotopySettings gradient_settings;
  gradient_settings.objective_step = ObjectiveStepKind::kTangentPredictor;
  gradient_settings.max_steps = 100;
  const EnergyRun gradient = SolveEnergy(gradient_settings);
  for (const bool newton : {true, false}) {
    HomotopySettings settings = gradient_settings;
    if (newton)
      settings.tangent.newton_cg_iterations = 20;
    else
      settings.tangent.quasi_newton_memory = 5;
    const EnergyRun run = SolveEnergy(settings);
    PrintSteps(run.result);
    ASSERT_TRUE(run.feasible_afresh) << run.result.message;
    EXPECT_TRUE(run.result.converged) << run.result.message;
    EXPECT_NEAR(run.result.objective, reference.result.objective,
                1e-4 * reference.result.objective)
        << newton;
    EXPECT_LT(run.result.steps.size(), gradient.result.steps.size()) << newton;
    EXPECT_LT(run.result.solver_iterations, gradient.result.solver_iterations) << newton;
  }
}

// The SQP finish (TangentStepSettings::finish_steps): the predictor cut off after 3
// steps is neither certified nor bracketed; the finish from its point, with no
// Levenberg-Marquardt corrector, ends certified (first-order error at most 1e-6) at the
// reference's optimum, feasible, returning the lowest feasible point it reached
// (measured: 12 steps, the reference's bisection 3,674 LM iterations).
TEST(Homotopy, SqpFinishCertifiesWhereThePredictorStopped) {
  HomotopySettings settings;
  settings.objective_step = ObjectiveStepKind::kTangentPredictor;
  settings.tangent.newton_cg_iterations = 20;
  settings.max_steps = 3;
  const EnergyRun cut = SolveEnergy(settings);
  PrintSteps(cut.result);
  ASSERT_TRUE(cut.feasible_afresh) << cut.result.message;
  EXPECT_FALSE(cut.result.converged) << cut.result.message;
  settings.tangent.finish_steps = 30;
  const EnergyRun finished = SolveEnergy(settings);
  PrintSteps(finished.result);
  ExpectCertifiedAtTheReference(finished);
  EXPECT_LT(finished.result.objective, cut.result.objective);
  int finish_steps = 0;
  double kept = cut.result.objective;
  for (const HomotopyStep& s : finished.result.steps) {
    if (s.stage != "finish") continue;
    ++finish_steps;
    EXPECT_EQ(s.iterations, 0);  // no LM corrector
    if (s.feasible && s.objective < kept) kept = s.objective;
  }
  EXPECT_GT(finish_steps, 0);
  EXPECT_LE(finish_steps, 30);
  EXPECT_DOUBLE_EQ(kept, finished.result.objective);  // the lowest feasible one kept
}

// kSqp: the first stage, then SQP steps alone (no predictor). On the energy problem
// they reach the reference optimum, certified, and every Levenberg-Marquardt iteration
// is the first stage's.
TEST(Homotopy, SqpStepsFromTheFirstFeasiblePointCertifyTheOptimum) {
  HomotopySettings settings;
  settings.objective_step = ObjectiveStepKind::kSqp;
  settings.tangent.finish_steps = 30;
  const EnergyRun run = SolveEnergy(settings);
  PrintSteps(run.result);
  ExpectCertifiedAtTheReference(run);
  ASSERT_FALSE(run.result.steps.empty());
  EXPECT_EQ(run.result.steps.front().stage, "feasibility");
  int sqp_steps = 0;
  for (size_t k = 1; k < run.result.steps.size(); ++k) {
    EXPECT_EQ(run.result.steps[k].stage, "finish") << k;
    EXPECT_EQ(run.result.steps[k].iterations, 0) << k;
    ++sqp_steps;
  }
  EXPECT_GT(sqp_steps, 0);
  EXPECT_EQ(run.result.solver_iterations, run.result.steps.front().iterations);

  // With no steps allowed it is the first feasible point, whose certificate fails.
  settings.tangent.finish_steps = 0;
  const EnergyRun none = SolveEnergy(settings);
  ASSERT_TRUE(none.feasible_afresh) << none.result.message;
  EXPECT_FALSE(none.result.converged) << none.result.message;
  EXPECT_EQ(none.result.steps.size(), 1u) << none.result.message;
  EXPECT_NE(none.result.message.find("not stationary"), std::string::npos)
      << none.result.message;
  EXPECT_GT(none.result.objective, run.result.objective + 1e-3);
}

// A stop request during the SQP steps (no LM solve, so no Ceres callback polls it)
// ends them at the next recorded step, interrupted and with the last kept point.
TEST(Homotopy, SqpStepsStopAtTheNextStepWhenAStopIsRequested) {
  const MinimumEnergy problem;
  EnergyStart start = EnergyGuess(problem);
  HomotopySettings settings;
  settings.objective_step = ObjectiveStepKind::kSqp;
  settings.tangent.finish_steps = 30;
  bool stop = false;
  settings.stop_requested = [&stop] { return stop; };
  const auto progress = [&stop](const HomotopyStep& s) {
    if (s.stage == "finish") stop = true;
  };
  const HomotopyResult r =
      RunHomotopy(problem, *start.map, start.layout.get(), settings, progress);
  EXPECT_TRUE(r.interrupted) << r.message;
  EXPECT_FALSE(r.converged) << r.message;
  int finish_steps = 0;
  for (const HomotopyStep& s : r.steps) finish_steps += s.stage == "finish";
  EXPECT_EQ(finish_steps, 1) << r.message;
}

// A start feasible on a nearby model (HomotopySettings::first_stage_bound finite, as
// the model continuation sets it) is projected onto the problem's constraints by
// Gauss-Newton corrections before the SQP steps: here the optimum for v <= 1.41, whose
// v rows are then up to 0.01 past v <= 1.4. No Levenberg-Marquardt iteration at all.
TEST(Homotopy, SqpProjectsAStartFromANearbyModelWithoutLevenbergMarquardt) {
  const MinimumEnergy nearby(1.41);
  auto layout = MakeLayout(nearby.spec(), StandardScheme(1, 8));
  auto map = MakeCrossGridMap(*layout);
  FillEnergyGuess(nearby, layout.get());
  HomotopySettings settings;
  settings.objective_step = ObjectiveStepKind::kSqp;
  settings.tangent.finish_steps = 30;
  const HomotopyResult there = RunHomotopy(nearby, *map, layout.get(), settings, nullptr);
  ASSERT_TRUE(there.converged) << there.message;
  const MinimumEnergy problem;
  {
    TranscriptionOptions options;
    const Transcription t = BuildTranscription(problem, *map, layout.get(), options);
    ASSERT_GT(CheckFeasibility(t).path.value, 1e-3);  // the start is not feasible here
  }
  settings.first_stage_bound = there.objective + settings.violation_tolerance;
  const HomotopyResult r = RunHomotopy(problem, *map, layout.get(), settings, nullptr);
  std::cout << r.message << "\n";
  ASSERT_FALSE(r.steps.empty());
  EXPECT_EQ(r.steps[0].stage, "projection");
  EXPECT_TRUE(r.steps[0].feasible);
  EXPECT_GT(r.steps[0].corrections, 0);
  EXPECT_EQ(r.solver_iterations, 0);
  EXPECT_TRUE(r.converged) << r.message;
  const EnergyRun& reference = ReferenceRun();
  EXPECT_NEAR(r.objective, reference.result.objective, 1e-4 * reference.result.objective);
  EXPECT_TRUE(FeasibleAfresh(problem, *map, layout.get(), r, settings));
}

// A warm start at an interior-point optimum: IPOPT stopped on the barrier problem of mu
// leaves the path rows v <= 1.4 about mu / z inside their bound, where the step's own
// estimate (active tolerance 1e-6) sees no stationary point. The certificate
// (TangentStepSettings::certificate_max_active_tolerance, tolerances up to 1e-3)
// certifies it at the first accepted point and the predictor stops there without a
// step; with the certificate off it takes steps and does not certify.
TEST(Homotopy, TangentPredictorStopsOnTheCertificateAtAnInteriorPointOptimum) {
  const MinimumEnergy problem;
  auto layout = MakeLayout(problem.spec(), StandardScheme(1, 8));
  auto map = MakeCrossGridMap(*layout);
  FillEnergyGuess(problem, layout.get());
  // At mu 1e-7 the step's estimate sees 1.4e-3 and the certificate 3.7e-7 (within the
  // tolerance 1e-6); at 1e-8 both certify, at 1e-6 neither (30 mu, as in
  // multipliers_test).
  constexpr double mu = 1e-7;
  {
    TranscriptionOptions options;
    options.bounds = BoundsMode::kCeresBounds;
    options.constraint_functions = true;
    const Transcription t = BuildTranscription(problem, *map, layout.get(), options);
    IpoptSettings ipopt;
    ipopt.tolerance = 1e-9;
    ipopt.constraint_tolerance = 1e-12;
    ipopt.mu_target = mu;
    const IpoptOutcome o = SolveWithIpopt(t, problem.spec(), layout.get(), ipopt);
    ASSERT_TRUE(o.succeeded) << o.status;
  }
  const std::vector<double> start(layout->state(0, 0),
                                  layout->state(0, 0) + layout->num_parameters());
  const double start_objective = layout->state(0, layout->grid(0).num_nodes() - 1)[2];
  const MultiplierEstimate fixed = EstimateMultipliersAt(problem, *map, layout.get());
  std::printf("mu %.0e: E(1) %.8f, at 1e-6: %s\n", mu, start_objective,
              DescribeOptimality(fixed).c_str());
  ASSERT_GT(fixed.first_order_error(),
            1e2 * HomotopySettings{}.tangent.stationarity_tolerance);
  for (const double certificate : {1e-3, 0.0}) {
    std::copy(start.begin(), start.end(), layout->state(0, 0));
    HomotopySettings settings;
    settings.objective_step = ObjectiveStepKind::kTangentPredictor;
    settings.tangent.certificate_max_active_tolerance = certificate;
    const HomotopyResult r = RunHomotopy(problem, *map, layout.get(), settings, nullptr);
    std::printf("certificate %.0e: %s; %zu steps, %d iterations, E(1) %.8f\n",
                certificate, r.message.c_str(), r.steps.size(), r.solver_iterations,
                r.objective);
    const bool stationary = r.message.find("stationary to") != std::string::npos;
    if (certificate > 0) {
      EXPECT_TRUE(r.converged) << r.message;
      EXPECT_TRUE(stationary) << r.message;
      EXPECT_EQ(r.steps.size(), 1u) << r.message;  // the feasibility stage alone
      EXPECT_NEAR(r.objective, start_objective, 1e-8);
    } else {
      EXPECT_FALSE(stationary) << r.message;
      EXPECT_GT(r.steps.size(), 1u) << r.message;
    }
  }
}

// At a feasible point that is not optimal, the predictor's direction d = -(grad f +
// J_A^T lambda) has no first-order change of the active constraints (J_A d = 0), while
// the plain negative gradient has.
TEST(Homotopy, TangentPredictorDirectionKeepsTheActiveConstraints) {
  FeasibleEnergyStart start;
  const MinimumEnergy& problem = start.problem;
  auto& layout = start.layout;
  auto& map = start.map;
  ASSERT_TRUE(start.first.feasible) << start.first.message;

  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  const Transcription probe =
      BuildTranscription(problem, *map, layout.get(), probe_options);
  const MultiplierEstimate m = EstimateMultipliers(probe, problem.spec(), *layout);
  ASSERT_EQ(m.stationarity_residual.size(), m.column_refs.size());
  ASSERT_EQ(static_cast<int>(m.column_refs.size()), m.columns);
  EXPECT_GT(m.stationarity, 1e-4);  // not optimal: a direction to move along

  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = VariableBlocks(probe);
  std::vector<int> active;
  for (size_t b = 0, k = 0; b < probe.residuals.size(); ++b) {
    const ResidualLabel& l = probe.residuals[b];
    if (l.kind != "defect" && l.kind != "path" && l.kind != "terminal" &&
        l.kind != "bound")
      continue;
    evaluate.residual_blocks.push_back(l.id);
    active.insert(active.end(), m.blocks[k].active.begin(), m.blocks[k].active.end());
    ++k;
  }
  ceres::CRSMatrix j;
  ASSERT_TRUE(probe.problem->Evaluate(evaluate, nullptr, nullptr, nullptr, &j));
  ASSERT_EQ(j.num_rows, static_cast<int>(active.size()));
  // Largest |J_A v| relative to the largest sum |J_rk v_k| over the active rows, v in
  // the scaled variables.
  auto active_change = [&](const std::vector<double>& v) {
    double worst = 0, size = 0;
    for (int r = 0; r < j.num_rows; ++r) {
      if (active[r] == 0) continue;
      double sum = 0, magnitude = 0;
      for (int k = j.rows[r]; k < j.rows[r + 1]; ++k) {
        const double term = j.values[k] * m.column_refs[j.cols[k]].scale * v[j.cols[k]];
        sum += term;
        magnitude += std::abs(term);
      }
      worst = std::max(worst, std::abs(sum));
      size = std::max(size, magnitude);
    }
    return worst / size;
  };
  std::vector<double> d, gradient(m.columns, 0.0);
  for (double s : m.stationarity_residual) d.push_back(-s);
  int objective_column = -1;
  const auto [group, component] = layout->LocateState(problem.spec().objective_state);
  const double* objective = layout->state(group, layout->grid(group).num_nodes() - 1);
  for (int c = 0; c < m.columns; ++c)
    if (m.column_refs[c].value == objective + component) objective_column = c;
  ASSERT_GE(objective_column, 0);
  gradient[objective_column] = -1.0;  // -grad f: only V(T)'s column
  std::cout << "active rows " << m.active_rows << ", |J_A d| / |J_A||d| "
            << active_change(d) << ", for -grad f " << active_change(gradient) << "\n";
  EXPECT_GT(m.active_rows, 0);
  EXPECT_LT(active_change(d), 1e-10);
  EXPECT_GT(active_change(gradient), 1e-2);
  // It lowers the objective: V(T)'s own component of d is negative.
  EXPECT_LT(d[objective_column], 0.0);
}

}  // namespace
}  // namespace ttc
