// The homotopy's second-order tangent steps (src/solve/tangent_step.h) on small
// problems with closed-form answers: the limited-memory BFGS model's secant equation,
// and projected conjugate gradients in a trust region on an equality-constrained
// quadratic.
#include "src/solve/tangent_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ttc {
namespace {

using Vector = std::vector<double>;

double Norm(const Vector& v) { return std::sqrt(Dot(v, v)); }

// The quadratic q(y) = y.H y / 2 + b.y, H = diag(1, 2, 3, 4), whose gradient is H y + b.
struct DiagonalQuadratic {
  Vector h = {1, 2, 3, 4}, b = {1, -1, 0.5, 2};
  Vector Gradient(const Vector& y) const {
    Vector g(y.size());
    for (size_t i = 0; i < y.size(); ++i) g[i] = h[i] * y[i] + b[i];
    return g;
  }
  Vector Times(const Vector& v) const {
    Vector out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = h[i] * v[i];
    return out;
  }
};

// After pairs from exact gradients, the model satisfies the newest secant equation
// H_k q_k = s_k (the BFGS update's defining property), and a pair without positive
// curvature (s.q <= 0) is skipped.
TEST(ReducedLbfgs, SatisfiesTheNewestSecantEquationAndSkipsNegativeCurvature) {
  const DiagonalQuadratic f;
  ReducedLbfgs model(5);
  const std::vector<Vector> points = {
      {0, 0, 0, 0}, {0.5, 0.1, -0.2, 0.3}, {0.2, 0.4, 0.1, -0.5}, {-0.3, 0.2, 0.6, 0.1}};
  for (const Vector& y : points) model.Accept(y, f.Gradient(y));
  ASSERT_EQ(model.pairs(), 3);
  Vector s(4), q(4);
  for (int i = 0; i < 4; ++i) {
    s[i] = points[3][i] - points[2][i];
    q[i] = f.Gradient(points[3])[i] - f.Gradient(points[2])[i];
  }
  const Vector hq = model.Apply(q);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(hq[i], s[i], 1e-12);
  // A step whose gradient change opposes it: no curvature, no pair.
  Vector y = points[3], r = f.Gradient(points[3]);
  y[0] += 0.1;
  r[0] -= 0.1;
  model.Accept(y, r);
  EXPECT_EQ(model.pairs(), 3);
  EXPECT_EQ(model.skipped(), 1);
}

// min r.d + d.H d / 2 s.t. a.d = 0, a = (1, 1, 1, 1): with a large radius, projected
// CG reaches the closed-form minimizer d* = -Z (Z^T H Z)^-1 Z^T r (here through the
// KKT conditions H d + r = mu a, a.d = 0: d_i = (mu - r_i) / h_i with mu from a.d = 0);
// with a small radius it stops on the boundary with a lower model value than at 0.
TEST(ProjectedSteihaugCg, ReachesTheConstrainedMinimizerOrStopsOnTheTrustRegion) {
  const DiagonalQuadratic f;
  const Vector r = {1, -2, 0.5, 0.25};
  const auto project = [](const Vector& v) {
    double mean = 0;
    for (double x : v) mean += x / v.size();
    Vector out(v);
    for (double& x : out) x -= mean;
    return out;
  };
  const auto times = [&f](const Vector& v) { return f.Times(v); };
  double sum_inverse = 0, sum_ratio = 0;
  for (int i = 0; i < 4; ++i) {
    sum_inverse += 1 / f.h[i];
    sum_ratio += r[i] / f.h[i];
  }
  const double mu = sum_ratio / sum_inverse;
  Vector expected(4);
  for (int i = 0; i < 4; ++i) expected[i] = (mu - r[i]) / f.h[i];

  const TruncatedNewtonStep full = ProjectedSteihaugCg(r, times, project, 100, 20, 1e-12);
  ASSERT_EQ(full.d.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(full.d[i], expected[i], 1e-10);
  EXPECT_FALSE(full.on_boundary);
  EXPECT_FALSE(full.negative_curvature);
  EXPECT_LE(full.products, 3);  // the tangent space has dimension 3
  double sum = 0;
  for (double x : full.d) sum += x;
  EXPECT_NEAR(sum, 0, 1e-12);
  // m(d*) = r.d* / 2 at the minimizer of a quadratic model.
  EXPECT_NEAR(full.model_change, 0.5 * Dot(r, expected), 1e-12);

  const double radius = 0.1 * Norm(expected);
  const TruncatedNewtonStep cut =
      ProjectedSteihaugCg(r, times, project, radius, 20, 1e-12);
  EXPECT_TRUE(cut.on_boundary);
  EXPECT_NEAR(Norm(cut.d), radius, 1e-12);
  EXPECT_LT(cut.model_change, 0);
  EXPECT_GT(cut.model_change, full.model_change);
}

// Negative curvature on the tangent space: the step goes to the boundary along it.
TEST(ProjectedSteihaugCg, FollowsNegativeCurvatureToTheBoundary) {
  const Vector r = {1, 0};
  const auto identity = [](const Vector& v) { return v; };
  const auto times = [](const Vector& v) { return Vector{-v[0], v[1]}; };
  const TruncatedNewtonStep step =
      ProjectedSteihaugCg(r, times, identity, 2.0, 10, 1e-12);
  EXPECT_TRUE(step.negative_curvature);
  EXPECT_NEAR(step.d[0], -2.0, 1e-12);
  EXPECT_NEAR(step.d[1], 0.0, 1e-12);
  EXPECT_NEAR(step.model_change, -2.0 - 2.0, 1e-12);  // r.d + d.H d / 2 = -2 - 2
}

}  // namespace
}  // namespace ttc
