// A trajectory problem of its own, written against the installed library
// (docs/library.md walks through it): the brachistochrone of a bead whose path angle
// gamma follows the commanded angle u through a fast first-order lag (an actuator with
// time constant tau), gamma on a fine grid, the point mass on a coarse one.
//   x' = v cos(gamma),  y' = v sin(gamma),  v' = g sin(gamma),  clock' = 1   (slow)
//   gamma' = (u - gamma) / tau                                              (fast)
// y points down. From rest at the origin to (x_f, y_f) in minimum time.
//
// The answer it checks: without the lag the optimum is the cycloid, whose path angle
// turns at the constant rate gamma' = -omega / 2 (omega = sqrt(g / R)). With gamma(0)
// free, the command u = gamma + tau gamma' makes the lagged angle follow that ramp
// exactly, so the minimum time is the classical one, T* = phi_f sqrt(R / g); a turn-rate
// limit of 4 rad/s (the cycloid needs 2.07) leaves it unchanged. Checked: the gradient of
// every defect and path block against ceres::GradientChecker; the two-timescale solve
// from 8/32 (with the limit), refined until every segment's local error is within 1e-4
// of its states' scales, and the standard 32 solve (without it) on its fixed mesh, each
// within 0.5% of T* and bracketed by the homotopy; the refined one passed by ttc's
// verify; the two within 2e-3 s (two brackets) of each other. Any failure: exit 1.
#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "src/check/verify.h"
#include "src/solve/mesh_refinement.h"
#include "src/solve/staged_solve.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace {

class LaggedBrachistochrone {
 public:
  // Indices into the full state (all groups, in group order).
  enum State { kX, kY, kV, kClock, kGamma };
  double g = 9.81;             // m/s^2
  double tau = 0.02;           // s, actuator time constant
  double x_final = 1.0;        // m
  double y_final = 1.0;        // m, below the start
  double max_turn_rate = 4.0;  // rad/s; the cycloid needs 2.07

  explicit LaggedBrachistochrone(bool turn_rate_limit = true) {
    spec_.name = "lagged-brachistochrone";
    spec_.groups = {{"point_mass",
                     {{"x", {-0.5, 1.5}, 1.0},
                      {"y", {-0.5, 1.5}, 1.0},
                      {"v", {-1.0, 10.0}, 4.0},
                      {"clock", {0.0, 5.0}, 1.0}}},
                    {"actuator", {{"gamma", {-1.0, 2.5}, 1.0}}}};
    spec_.controls = {{"u", {-1.0, 2.5}, 1.0}};
    if (turn_rate_limit)
      spec_.path_constraints = {{"turn_rate", {-max_turn_rate, max_turn_rate}, 4.0}};
    spec_.initial_conditions = {{kX, 0.0}, {kY, 0.0}, {kV, 0.0}, {kClock, 0.0}};
    spec_.final_conditions = {{kX, x_final}, {kY, y_final}};
    spec_.final_time = {"T", {0.1, 5.0}, 1.0};
    spec_.objective_state = kClock;  // clock(T) = T: minimum time
    spec_.objective_bound_scale = 1e-3;
  }

  const ttc::ProblemSpec& spec() const { return spec_; }

  template <typename T>
  void Rates(const T* x, const T* u, const T& /*t*/, T* xdot) const {
    using std::cos;
    using std::sin;
    xdot[kX] = x[kV] * cos(x[kGamma]);
    xdot[kY] = x[kV] * sin(x[kGamma]);
    xdot[kV] = g * sin(x[kGamma]);
    xdot[kClock] = T(1.0);
    xdot[kGamma] = (u[0] - x[kGamma]) / tau;
  }
  template <typename T>
  void PathConstraints(const T* x, const T* u, const T& /*t*/, T* c) const {
    // Writes as many entries as the spec declares: none without the limit.
    if (!spec_.path_constraints.empty()) c[0] = (u[0] - x[kGamma]) / tau;  // gamma'
  }
  template <typename T>
  void TerminalConstraints(const T* /*x_final*/, T* /*c*/) const {}

  // The cycloid x = R (phi - sin phi), y = R (1 - cos phi) through (x_f, y_f), reached
  // at phi_f; (phi - sin phi) / (1 - cos phi) increases from 0 to infinity on (0, 2 pi).
  double ClassicalTime() const {
    const double pi = std::acos(-1.0);
    double lo = 1e-9, hi = 2 * pi - 1e-9;
    for (int k = 0; k < 200; ++k) {
      const double phi = 0.5 * (lo + hi);
      ((phi - std::sin(phi)) / (1 - std::cos(phi)) < x_final / y_final ? lo : hi) = phi;
    }
    const double phi_f = 0.5 * (lo + hi);
    const double radius = y_final / (1 - std::cos(phi_f));
    return phi_f * std::sqrt(radius / g);
  }

  // The guess on any mesh: sliding down the straight chord with gamma and u held at its
  // angle. It solves the equations exactly (uniform acceleration along the chord, 0.639
  // s), so the homotopy's first stage starts feasible and the rest only lowers T.
  void FillGuess(ttc::VariableLayout* layout) const {
    const double angle = std::atan2(y_final, x_final);
    const double length = std::hypot(x_final, y_final);
    const double acceleration = g * std::sin(angle);
    const double final_time = std::sqrt(2 * length / acceleration);
    *layout->final_time() = final_time;
    for (int group = 0; group < layout->num_groups(); ++group) {
      const int first = spec_.first_state_of_group(group);
      for (int node = 0; node < layout->grid(group).num_nodes(); ++node) {
        const double t = layout->grid(group).node_tau[node] * final_time;
        const double s = 0.5 * acceleration * t * t;
        const double full[] = {s * std::cos(angle), s * std::sin(angle), acceleration * t,
                               t, angle};
        for (int k = 0; k < layout->num_states(group); ++k)
          layout->state(group, node)[k] = full[first + k];
      }
    }
    for (int point = 0; point < layout->num_control_points(); ++point)
      layout->control(point)[0] = angle;
  }

 private:
  ttc::ProblemSpec spec_;
};

// Every defect and path block against central differences, at the guess moved off the
// chord (so that the turn-rate hinge is active somewhere and the trigonometry is
// generic). Returns the number of blocks that fail.
int CheckGradients(const LaggedBrachistochrone& problem, const ttc::Scheme& scheme) {
  auto layout = ttc::MakeLayout(problem.spec(), scheme);
  auto map = ttc::MakeCrossGridMap(*layout);
  problem.FillGuess(layout.get());
  double* values = layout->state(0, 0);
  for (int k = 0; k < layout->num_parameters() - 1; ++k)  // not T
    values[k] += 0.05 * std::sin(1.0 + 7.0 * k);
  ttc::ApplyBoundaryConditions(problem.spec(), layout.get());
  const ttc::Transcription t = ttc::BuildTranscription(problem, *map, layout.get(), {});
  int checked = 0, failed = 0;
  for (const ttc::ResidualLabel& label : t.residuals) {
    if (label.kind != "defect" && label.kind != "path") continue;
    std::vector<double*> blocks;
    t.problem->GetParameterBlocksForResidualBlock(label.id, &blocks);
    // Ridders' first step is 1e-2 of each parameter by default: wide enough to cross
    // the turn-rate hinge's kink from a point near it. Start at 1e-6 instead.
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-6;
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    const ceres::GradientChecker checker(
        t.problem->GetCostFunctionForResidualBlock(label.id), no_manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    ++checked;
    if (!checker.Probe(blocks.data(), 1e-6, &results)) {
      ++failed;
      std::printf("gradient check failed: %s\n%s\n", label.Name().c_str(),
                  results.error_log.c_str());
    }
  }
  std::printf("%s: %d defect and path blocks gradient-checked, %d failed\n",
              scheme.Describe().c_str(), checked, failed);
  return checked > 0 ? failed : 1;
}

// What each solve is checked against.
struct Outcome {
  bool ok = false;
  double final_time = 0;
};

// `accurate`: the mesh was refined to verify's local error tolerance, so verify must
// pass whole; otherwise (a fixed mesh) every check but the local error must.
Outcome Check(const std::string& what, const ttc::HomotopyResult& result,
              const ttc::VerifyReport& verify, double final_time, double classical_time,
              bool accurate) {
  std::printf("%s: %s\n", what.c_str(), result.message.c_str());
  for (const ttc::ResidualWorst& worst : verify.residuals) {
    if (worst.kind == "bound") continue;
    std::printf("  worst %s %s: %.2e scaled at %s\n", worst.kind.c_str(),
                worst.group.c_str(), worst.scaled, worst.where.c_str());
  }
  for (const std::string& failure : verify.Failures())
    std::printf("  verify: %s not within tolerance\n", failure.c_str());
  const double error = final_time / classical_time - 1;
  std::printf(
      "  T = %.6f s (classical %.6f s, %+.4f%%), %d iterations, propagation %.2e, "
      "local error %.2e, "
      "verify %s\n",
      final_time, classical_time, 100 * error, result.solver_iterations,
      verify.propagation.max_scaled, verify.local_error.max_scaled,
      verify.ok()                     ? "passed"
      : accurate                      ? "FAILED"
      : verify.Failures().size() == 1 &&
              verify.Failures()[0] == "local error"
          ? "passed but for the local error (a fixed mesh)"
          : "FAILED");
  const bool within = std::abs(error) <= 0.005;
  if (!result.converged) std::printf("  FAILED: the homotopy did not bracket T\n");
  if (!within) std::printf("  FAILED: T is not within 0.5%% of the classical time\n");
  bool verified = true;
  for (const std::string& failure : verify.Failures()) {
    if (accurate || failure != "local error") verified = false;
  }
  if (!verified) std::printf("  FAILED: verify\n");
  return {result.converged && verified && within, final_time};
}

// The two-timescale scheme through SolveRefined: the guess on any mesh comes from the
// problem; the solve (SolveStaged's, with its strategies for fine meshes: none at 8
// coarse segments) is repeated on meshes bisected where the local error is above the
// tolerance, each group on its own.
Outcome SolveTwoTimescale(const LaggedBrachistochrone& problem, const ttc::Scheme& scheme,
                          double classical_time) {
  const ttc::StagedProblem<LaggedBrachistochrone> staged{
      problem, [&problem](ttc::VariableLayout* layout) { problem.FillGuess(layout); },
      scheme};
  ttc::HomotopySettings settings;
  settings.bracket = 1e-3;     // s
  settings.first_step = 0.02;  // s below the chord's 0.639 s
  ttc::MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;  // verify's default local error tolerance
  const ttc::RefinedSolution refined =
      ttc::SolveRefined(staged, nullptr, settings, nullptr, mesh);
  for (const ttc::MeshPass& pass : refined.history) {
    std::printf("  mesh %d/%d: largest local error %.2e, T %.6f s, %d iterations\n",
                pass.scheme.segments[0], pass.scheme.segments[1], pass.max_error,
                pass.objective, pass.iterations);
  }
  const ttc::VerifyReport verify =
      ttc::Verify(problem, *refined.solution.map, refined.solution.layout.get(), {});
  const ttc::Scheme solved =
      ttc::SchemeOfLayout(scheme.name, *refined.solution.layout);
  return Check(solved.Describe(), refined.solution.result, verify,
               *refined.solution.layout->final_time(), classical_time,
               /*accurate=*/true);
}

// The standard scheme through RunHomotopy directly, on a layout built here.
Outcome SolveStandard(const LaggedBrachistochrone& problem, const ttc::Scheme& scheme,
                      double classical_time) {
  std::unique_ptr<ttc::VariableLayout> layout = ttc::MakeLayout(problem.spec(), scheme);
  std::unique_ptr<ttc::CrossGridMap> map = ttc::MakeCrossGridMap(*layout);
  problem.FillGuess(layout.get());
  ttc::ApplyBoundaryConditions(problem.spec(), layout.get());
  ttc::HomotopySettings settings;
  settings.bracket = 1e-3;
  settings.first_step = 0.02;
  const ttc::HomotopyResult result =
      ttc::RunHomotopy(problem, *map, layout.get(), settings, nullptr);
  const ttc::VerifyReport verify = ttc::Verify(problem, *map, layout.get(), {});
  return Check(scheme.Describe(), result, verify, *layout->final_time(), classical_time,
               /*accurate=*/false);
}

}  // namespace

int main() {
  const LaggedBrachistochrone problem;
  const double classical_time = problem.ClassicalTime();
  const ttc::Scheme two_timescale = ttc::TwoTimescaleScheme(2, 8, 4);
  int failures = CheckGradients(problem, two_timescale);
  const Outcome a = SolveTwoTimescale(problem, two_timescale, classical_time);
  // Without the turn-rate limit (inactive at the optimum): on the standard scheme the
  // limit holds only at the control points, and the control quartic overshoots it
  // between them (docs/library.md, "Schemes").
  const LaggedBrachistochrone unlimited(/*turn_rate_limit=*/false);
  const Outcome b = SolveStandard(unlimited, ttc::StandardScheme(2, 32), classical_time);
  const double disagreement = std::abs(a.final_time - b.final_time);
  std::printf("schemes differ by %.2e s (allowed 2e-3)\n", disagreement);
  if (!a.ok) ++failures;
  if (!b.ok) ++failures;
  if (disagreement > 2e-3) {
    std::printf("FAILED: the schemes disagree\n");
    ++failures;
  }
  std::printf("lagged_brachistochrone: %s\n", failures == 0 ? "passed" : "FAILED");
  return failures == 0 ? 0 : 1;
}
