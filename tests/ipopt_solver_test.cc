// IPOPT on the multi-rate transcription, against a problem with a closed-form optimum:
// the two-rate oscillator with its control free in [-1, 1] and w(T) minimised. Since
// w(T) = integral of x and x' = u + eps y1, every instant wants u as small as it can be:
// u* = -1 throughout, and
//   w*(T) = x0 T - T^2 / 2 + (eps / omega^2) (1 - cos(omega T)).
// In the discrete problem the last control point has no influence on w(T) (measured:
// IPOPT leaves it anywhere inside its bounds), so the checks are: every other control
// point at -1, w(T) as good as the discrete trajectory with u = -1 held fixed (which
// IPOPT finds as a pure feasibility problem, to its tolerance), and that trajectory's
// w(T) within this mesh's discretization error of the closed form.
#include "src/solve/ipopt_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "problems/two_rate_oscillator/two_rate_oscillator.h"
#include "src/solve/feasibility.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace ttc {
namespace {

class MinimumW {
 public:
  explicit MinimumW(double upper = 1.0) : spec_(oscillator_.spec()) {
    spec_.controls = {{"u", {-1.0, upper}, 1.0}};
    spec_.objective_state = 3;  // w
  }
  // T free as well: the defects become bilinear in T and the rates, so the Lagrangian's
  // Hessian has T-state entries besides the path constraint's y1-y2 ones.
  void FreeFinalTime() { spec_.final_time.bounds = {1.5, 2.5}; }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T& t, T* xdot) const {
    oscillator_.Rates(x, u, t, xdot);
  }
  template <typename T>
  void PathConstraints(const T* x, const T* u, const T& t, T* g) const {
    oscillator_.PathConstraints(x, u, t, g);
  }
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    oscillator_.TerminalConstraints(x, g);
  }
  double ExactMinimum() const {
    const TwoRateOscillator& o = oscillator_;
    const double T = o.final_time;
    return o.x0 * T - 0.5 * T * T +
           o.eps / (o.omega * o.omega) * (1 - std::cos(o.omega * T));
  }

 private:
  TwoRateOscillator oscillator_;
  ProblemSpec spec_;
};

struct OscillatorNlp {
  explicit OscillatorNlp(double upper = 1.0, bool free_final_time = false,
                         int segments = 8)
      : problem(upper), segments(segments) {
    if (free_final_time) problem.FreeFinalTime();
    Start();
  }
  int segments;
  MinimumW problem;
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
  void Start() {
    layout = MakeLayout(problem.spec(), TwoTimescaleScheme(2, segments, 4));
    map = MakeCrossGridMap(*layout);
    // A poor start: everything at rest but the boundary conditions, u = +1 (the worst).
    std::fill(layout->state(0, 0), layout->state(0, 0) + layout->num_parameters(), 0.0);
    for (int p = 0; p < layout->num_control_points(); ++p)
      layout->control(p)[0] = problem.spec().controls[0].bounds.upper;
    *layout->final_time() = 2.0;
    ApplyBoundaryConditions(problem.spec(), layout.get());
  }
  IpoptOutcome Solve(const IpoptSettings& settings) {
    TranscriptionOptions options;
    options.bounds = BoundsMode::kCeresBounds;
    options.constraint_functions = true;
    const Transcription t = BuildTranscription(problem, *map, layout.get(), options);
    return SolveWithIpopt(t, problem.spec(), layout.get(), settings);
  }
  double W() const {
    return layout->state(1, layout->grid(1).num_nodes() - 1)[2];  // fast group: y1 y2 w
  }
};

TEST(SolveWithIpopt, FindsTheClosedFormOptimumAndTheHomotopysCheckAgrees) {
  OscillatorNlp s;
  const IpoptOutcome cold = s.Solve({});
  EXPECT_TRUE(cold.succeeded) << cold.status;
  EXPECT_EQ(cold.status, "Solve_Succeeded");
  EXPECT_DOUBLE_EQ(cold.objective, s.W());  // the layout holds the returned point
  for (int p = 0; p + 1 < s.layout->num_control_points(); ++p) {
    EXPECT_NEAR(s.layout->control(p)[0], -1.0, 1e-6) << "control point " << p;
  }
  OscillatorNlp fixed(-1.0);  // u = -1 everywhere: the constraints alone decide
  const IpoptOutcome held = fixed.Solve({});
  ASSERT_TRUE(held.succeeded) << held.status;
  EXPECT_LE(cold.objective, held.objective + 1e-7);
  std::printf("w(T): free %.9f, u = -1 held %.9f, closed form %.9f\n", cold.objective,
              held.objective, s.problem.ExactMinimum());
  EXPECT_NEAR(held.objective, s.problem.ExactMinimum(), 1e-4);  // measured 2.2e-5
  // Feasible by the homotopy's own acceptance test, on its own (hinge) residuals.
  const Transcription check = BuildTranscription(s.problem, *s.map, s.layout.get(), {});
  EXPECT_TRUE(CheckFeasibility(check).feasible(1e-6, 1e-6));
}

TEST(SolveWithIpopt, NlpSizeIsTheTranscriptions) {
  OscillatorNlp s;
  TranscriptionOptions options;
  options.bounds = BoundsMode::kCeresBounds;
  options.constraint_functions = true;
  const Transcription t = BuildTranscription(s.problem, *s.map, s.layout.get(), options);
  IpoptSettings settings;
  settings.max_iterations = 1;
  const IpoptOutcome o = SolveWithIpopt(t, s.problem.spec(), s.layout.get(), settings);
  EXPECT_EQ(o.rows, t.problem->NumResiduals());
  // Free columns: Ceres' tangent size with T fixed (bounds equal) as a constant block.
  EXPECT_EQ(o.cols, t.problem->NumParameters() -
                        static_cast<long>(s.problem.spec().initial_conditions.size()) -
                        1 /* T */);
  EXPECT_GT(o.jacobian_nonzeros, o.rows);
  EXPECT_EQ(o.iterations, 1);
  EXPECT_EQ(o.status, "Maximum_Iterations_Exceeded");
  EXPECT_FALSE(o.succeeded);
}

TEST(SolveWithIpopt, WarmStartFromTheOptimumNeedsFewerIterations) {
  OscillatorNlp s;
  const IpoptOutcome cold = s.Solve({});
  ASSERT_TRUE(cold.succeeded);
  IpoptSettings warm_settings;
  warm_settings.warm = true;
  const IpoptOutcome warm = s.Solve(warm_settings);
  EXPECT_TRUE(warm.succeeded) << warm.status;
  EXPECT_NEAR(warm.objective, cold.objective, 1e-7);
  EXPECT_LT(warm.iterations, cold.iterations);
}

TEST(SolveWithIpopt, ExactHessianFindsTheSameOptimumInFewerIterations) {
  OscillatorNlp quasi_newton, exact;
  const IpoptOutcome a = quasi_newton.Solve({});
  IpoptSettings settings;
  settings.hessian = IpoptHessian::kExact;
  const IpoptOutcome b = exact.Solve(settings);
  ASSERT_TRUE(a.succeeded) << a.status;
  EXPECT_EQ(b.status, "Solve_Succeeded");
  EXPECT_NEAR(b.objective, a.objective, 1e-7);
  EXPECT_LT(b.iterations, a.iterations);
  EXPECT_GE(b.hessian_evaluations, b.iterations - 2);  // not at every trial point
  EXPECT_GT(b.hessian_nonzeros, 0);
  EXPECT_EQ(a.hessian_nonzeros, 0);
  std::printf("iterations: limited-memory %d, exact %d (%ld Hessian nonzeros)\n",
              a.iterations, b.iterations, b.hessian_nonzeros);
}

// IPOPT's own derivative checker (finite differences of our Jacobian, column by column
// over the whole NLP) against our block-by-block Hessian, at a start where both the
// path constraint's curvature and the T-rate coupling are nonzero.
TEST(SolveWithIpopt, ExactHessianPassesIpoptsDerivativeChecker) {
  // 2 slow segments: IPOPT 3.11's second-order checker costs minutes at 8.
  OscillatorNlp s(1.0, /*free_final_time=*/true, /*segments=*/2);
  for (int p = 0; p < s.layout->num_control_points(); ++p)
    s.layout->control(p)[0] = 0.3 * std::sin(1.0 + p);
  for (int g = 0; g < 2; ++g) {
    for (int n = 1; n < s.layout->grid(g).num_nodes(); ++n) {
      for (int k = 0; k < (g == 0 ? 1 : 3); ++k)
        s.layout->state(g, n)[k] = 0.5 + 0.1 * std::cos(3.0 * n + k + g);
    }
  }
  const std::string log = ::testing::TempDir() + "ipopt_derivative_check.txt";
  std::remove(log.c_str());
  IpoptSettings settings;
  settings.hessian = IpoptHessian::kExact;
  settings.derivative_test = true;
  settings.output_file = log;
  settings.max_iterations = 0;
  s.Solve(settings);
  std::ifstream in(log);
  ASSERT_TRUE(in) << log;
  const std::string text((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Starting derivative checker for second derivatives"),
            std::string::npos)
      << text.substr(0, 2000);
  EXPECT_NE(text.find("No errors detected by derivative checker"), std::string::npos)
      << text.substr(0, 4000);
}

TEST(SolveWithIpopt, StopsWhenAskedAndSaysSo) {
  OscillatorNlp s;
  IpoptSettings settings;
  int polls = 0;
  settings.stop_requested = [&polls] { return ++polls > 2; };
  const IpoptOutcome o = s.Solve(settings);
  EXPECT_TRUE(o.interrupted);
  EXPECT_EQ(o.status, "User_Requested_Stop");
  EXPECT_FALSE(o.succeeded);
}

TEST(SolveWithIpopt, RejectsAHingeTranscription) {
  OscillatorNlp s;
  const Transcription hinges = BuildTranscription(s.problem, *s.map, s.layout.get(), {});
  EXPECT_THROW(SolveWithIpopt(hinges, s.problem.spec(), s.layout.get(), {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttc
