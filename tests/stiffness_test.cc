// The stiffness report on linear systems whose eigenvalues are known in closed form.
#include "src/check/stiffness.h"

#include <gtest/gtest.h>

#include <cmath>

#include "problems/two_rate_oscillator/two_rate_oscillator.h"
#include "src/check/verify.h"
#include "src/transcription/scheme.h"

namespace ttc {
namespace {

// A linear two-group system with eigenvalues known at every t:
//   x'  = -0.5 x + y1                      (slow: its block is -0.5)
//   y1' = -3 y1 + 4 y2 + x                 (fast: -3 +- 4i on y1, y2,
//   y2' = -4 y1 - 3 y2                      and 2 + t on y3 alone, growing)
//   y3' = (2 + t) y3 + y1
class KnownModes {
 public:
  KnownModes() {
    spec_.name = "known-modes";
    spec_.groups = {{"slow", {{"x", {}, 1.0}}},
                    {"fast", {{"y1", {}, 1.0}, {"y2", {}, 1.0}, {"y3", {}, 0.5}}}};
    spec_.controls = {{"u", {}, 1.0}};
    spec_.final_time = {"T", {2.0, 2.0}, 1.0};
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T& t, T* xdot) const {
    xdot[0] = -0.5 * x[0] + x[1] + 0.0 * u[0];
    xdot[1] = -3.0 * x[1] + 4.0 * x[2] + x[0];
    xdot[2] = -4.0 * x[1] - 3.0 * x[2];
    xdot[3] = (2.0 + t) * x[3] + x[1];
  }
  template <typename T>
  void PathConstraints(const T*, const T*, const T&, T*) const {}
  template <typename T>
  void TerminalConstraints(const T*, T*) const {}

 private:
  ProblemSpec spec_;
};

template <class Problem>
StiffnessReport StiffnessOf(const Problem& problem, int slow, int ratio, double T,
                            double value) {
  auto layout = MakeLayout(problem.spec(), TwoTimescaleScheme(2, slow, ratio));
  auto map = MakeCrossGridMap(*layout);
  *layout->final_time() = T;
  for (int g = 0; g < 2; ++g) {
    for (int n = 0; n < layout->grid(g).num_nodes(); ++n) {
      for (int k = 0; k < layout->num_states(g); ++k) layout->state(g, n)[k] = value;
    }
  }
  for (int p = 0; p < layout->num_control_points(); ++p) layout->control(p)[0] = 1.0;
  return EstimateStiffness(problem, *map, *layout);
}

TEST(Stiffness, GroupJacobianIsTheBlockOfTheLinearSystem) {
  const KnownModes problem;
  const Eigen::MatrixXd fast =
      GroupJacobian(problem, {1, 2, 3, 4}, {1}, 0.5, /*first=*/1, /*size=*/3);
  Eigen::MatrixXd expected(3, 3);
  expected << -3, 4, 0, -4, -3, 0, 1, 0, 2.5;
  EXPECT_EQ((fast - expected).norm(), 0.0) << fast;
  const Eigen::MatrixXd slow = GroupJacobian(problem, {1, 2, 3, 4}, {1}, 0.5, 0, 1);
  ASSERT_EQ(slow.rows(), 1);
  EXPECT_EQ(slow(0, 0), -0.5);
}

TEST(Stiffness, EigenvaluesAndScaledModesOfAKnownBlock) {
  // lambda = +-10i, eigenvector (1, +-10i): equal in the scaled coordinates (1, 10).
  Eigen::MatrixXd j(2, 2);
  j << 0, 1, -100, 0;
  const std::vector<Mode> modes = ModesOf(j, {1.0, 10.0});
  ASSERT_EQ(modes.size(), 2u);
  for (const Mode& m : modes) {
    EXPECT_NEAR(m.lambda.real(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(m.lambda.imag()), 10.0, 1e-12);
    EXPECT_NEAR(m.participation[0], 1.0, 1e-12);
    EXPECT_NEAR(m.participation[1], 1.0, 1e-12);
  }
  EXPECT_EQ(DescribeMode(modes[0], {"p", "q"}), "p 1.00 q 1.00");
  // With scales (1, 1) the velocity component is ten times the position one.
  EXPECT_EQ(DescribeMode(ModesOf(j, {1.0, 1.0})[0], {"p", "q"}), "q 1.00");
}

TEST(Stiffness, SegmentsCarryTheLargestModulusAndRealPartTimesTheirLength) {
  const KnownModes problem;
  const double T = 2.0;
  const StiffnessReport r = StiffnessOf(problem, 4, 3, T, 0.7);
  ASSERT_EQ(r.groups.size(), 2u);
  const GroupStiffness& slow = r.groups[0];
  ASSERT_EQ(slow.segments.size(), 4u);
  for (const SegmentStiffness& s : slow.segments) {
    EXPECT_NEAR(s.max_abs_lambda, 0.5, 1e-12);
    EXPECT_NEAR(s.max_abs_lambda_h, 0.5 * T / 4, 1e-12);
    EXPECT_NEAR(s.max_real_lambda_h, -0.5 * T / 4, 1e-12);
    EXPECT_EQ(s.mode_of_max_abs, "x 1.00");
  }
  const GroupStiffness& fast = r.groups[1];
  ASSERT_EQ(fast.segments.size(), 12u);
  ASSERT_EQ(fast.nodes.size(), 25u);
  const double h = T / 12;
  for (size_t i = 0; i < fast.segments.size(); ++i) {
    const SegmentStiffness& s = fast.segments[i];
    EXPECT_NEAR(s.t_end - s.t_start, h, 1e-12);
    // |-3 +- 4i| = 5 exceeds 2 + t everywhere on [0, 2].
    EXPECT_NEAR(s.max_abs_lambda, 5.0, 1e-10) << i;
    EXPECT_NEAR(s.max_abs_lambda_h, 5.0 * h, 1e-10) << i;
    EXPECT_NEAR(s.lambda_of_max_abs.real(), -3.0, 1e-10) << i;
    EXPECT_NEAR(std::abs(s.lambda_of_max_abs.imag()), 4.0, 1e-10) << i;
    // The growing mode is largest at the segment's end node, and lives on y3 alone.
    EXPECT_NEAR(s.max_real_lambda, 2.0 + s.t_end, 1e-10) << i;
    EXPECT_NEAR(s.max_real_lambda_h, (2.0 + s.t_end) * h, 1e-10) << i;
    EXPECT_NEAR(s.t_of_max_real, s.t_end, 1e-12) << i;
    EXPECT_EQ(s.mode_of_max_real, "y3 1.00") << i;
  }
  EXPECT_NEAR(fast.max_real_lambda_h, 4.0 * h, 1e-10);
  EXPECT_EQ(fast.worst_real_segment, 11);
  const std::string text = Describe(r);
  EXPECT_NE(text.find("fast"), std::string::npos) << text;
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j["groups"][1]["segments"].size(), 12u);
  EXPECT_NEAR(j["groups"][1]["segments"][11]["max_real_lambda_h"].get<double>(), 4 * h,
              1e-10);
}

TEST(Stiffness, TwoRateOscillatorsFastBlockIsPureImaginaryAtOmega) {
  // y1' = omega y2, y2' = -omega y1, w' = x: lambda = +-i omega, 0.
  const TwoRateOscillator problem;
  const StiffnessReport r = StiffnessOf(problem, 8, 4, problem.final_time, 0.3);
  const double h = problem.final_time / 32;
  const GroupStiffness& fast = r.groups[1];
  ASSERT_EQ(fast.segments.size(), 32u);
  for (const SegmentStiffness& s : fast.segments) {
    EXPECT_NEAR(s.max_abs_lambda_h, problem.omega * h, 1e-10);
    EXPECT_NEAR(s.max_real_lambda_h, 0.0, 1e-10);
    EXPECT_EQ(s.mode_of_max_abs, "y1 1.00 y2 1.00");
  }
  // The slow block x' = u + eps y1 does not depend on x.
  EXPECT_NEAR(r.groups[0].max_abs_lambda_h, 0.0, 1e-12);
}

}  // namespace
}  // namespace ttc
