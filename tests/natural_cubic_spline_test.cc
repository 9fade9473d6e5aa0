// NaturalCubicSpline (model.md section 4, Tables A4 and A11): interpolation, the
// natural end conditions, C2 continuity, clamping, agreement with an independent
// implementation, and derivatives through ceres::Jet.
#include "aero/natural_cubic_spline.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace ttc::aero {
namespace {

// The uneven knot sets the model uses: Cn,o beta breakpoints and Table A11 alpha.
constexpr std::array<double, 7> kBetaKnots = {-10, -5, -2, 0, 2, 5, 10};
constexpr std::array<double, 11> kDampingKnots = {0,  5,  10, 12, 14, 16,
                                                  18, 20, 22, 25, 30};

template <std::size_t N>
std::array<double, N> RandomData(std::mt19937* rng) {
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  std::array<double, N> y;
  for (double& v : y) v = dist(*rng);
  return y;
}

// Independent reference: second derivatives from the tridiagonal system solved with the
// Thomas algorithm, then the spline evaluated in power form on the located interval.
// Shares nothing with the class but the definition of a natural cubic spline.
class ReferenceSpline {
 public:
  ReferenceSpline(std::vector<double> x, std::vector<double> y)
      : x_(std::move(x)), y_(std::move(y)), m_(x_.size(), 0.0) {
    const int n = static_cast<int>(x_.size());
    const int k = n - 2;  // interior unknowns M_1 .. M_{n-2}
    std::vector<double> sub(k), diag(k), sup(k), rhs(k);
    for (int i = 1; i + 1 < n; ++i) {
      const double h0 = x_[i] - x_[i - 1];
      const double h1 = x_[i + 1] - x_[i];
      sub[i - 1] = h0;
      diag[i - 1] = 2.0 * (h0 + h1);
      sup[i - 1] = h1;
      rhs[i - 1] = 6.0 * ((y_[i + 1] - y_[i]) / h1 - (y_[i] - y_[i - 1]) / h0);
    }
    // Forward sweep, back substitution.
    for (int i = 1; i < k; ++i) {
      const double w = sub[i] / diag[i - 1];
      diag[i] -= w * sup[i - 1];
      rhs[i] -= w * rhs[i - 1];
    }
    for (int i = k - 1; i >= 0; --i) {
      const double next = (i + 1 < k) ? m_[i + 2] : 0.0;
      m_[i + 1] = (rhs[i] - sup[i] * next) / diag[i];
    }
  }

  double operator()(double x) const {
    if (x <= x_.front()) return y_.front();
    if (x >= x_.back()) return y_.back();
    const int i =
        static_cast<int>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin()) - 1;
    const double h = x_[i + 1] - x_[i];
    const double t = x - x_[i];
    const double b = (y_[i + 1] - y_[i]) / h - h * (2.0 * m_[i] + m_[i + 1]) / 6.0;
    const double c = m_[i] / 2.0;
    const double d = (m_[i + 1] - m_[i]) / (6.0 * h);
    return y_[i] + t * (b + t * (c + t * d));
  }

  double second_derivative(int i) const { return m_[i]; }

 private:
  std::vector<double> x_, y_, m_;
};

// Value, first and second derivative at x0 of the cubic through f at x0 + s d for the
// four offsets s. Exact for a cubic, so it recovers one spline piece from samples that
// lie inside that piece only (a one-sided view of the knot).
Eigen::Vector3d CubicDerivativesAt(const std::array<double, 4>& s,
                                   const std::array<double, 4>& f, double d) {
  Eigen::Matrix4d vandermonde;
  Eigen::Vector4d values;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) vandermonde(r, c) = std::pow(s[r], c);
    values(r) = f[r];
  }
  const Eigen::Vector4d coef = vandermonde.fullPivLu().solve(values);
  return {coef(0), coef(1) / d, 2.0 * coef(2) / (d * d)};
}

// Value, slope and curvature at x0 of the spline piece on one side of x0 (side = -1 or
// +1), from samples at x0 + side * {1, 2, 3, 4} d only.
template <typename F>
Eigen::Vector3d OneSided(const F& f, double x0, double side, double d) {
  return CubicDerivativesAt({side, 2 * side, 3 * side, 4 * side},
                            {f(x0 + side * d), f(x0 + 2 * side * d), f(x0 + 3 * side * d),
                             f(x0 + 4 * side * d)},
                            d);
}

template <std::size_t N>
void ExpectPassesThroughKnots(const std::array<double, N>& knots, std::mt19937* rng) {
  const NaturalCubicSpline<static_cast<int>(N)> spline(knots);
  for (int trial = 0; trial < 20; ++trial) {
    const std::array<double, N> y = RandomData<N>(rng);
    for (std::size_t i = 0; i < N; ++i) {
      EXPECT_NEAR(spline.Evaluate(y, knots[i]), y[i], 1e-14) << "knot " << i;
    }
  }
}

TEST(NaturalCubicSplineTest, PassesThroughEveryKnot) {
  std::mt19937 rng(1);
  ExpectPassesThroughKnots(kBetaKnots, &rng);
  ExpectPassesThroughKnots(kDampingKnots, &rng);
}

template <std::size_t N>
void ExpectLinearReproduced(const std::array<double, N>& knots) {
  const NaturalCubicSpline<static_cast<int>(N)> spline(knots);
  // A line has zero second derivative everywhere, so it satisfies the natural end
  // conditions and is its own spline.
  for (const auto& [a, b] :
       {std::pair{0.3, -1.7}, std::pair{-2.0, 0.05}, std::pair{5.0, 0.0}}) {
    std::array<double, N> y;
    for (std::size_t i = 0; i < N; ++i) y[i] = a + b * knots[i];
    for (double x = knots[0]; x <= knots[N - 1]; x += 0.137) {
      EXPECT_NEAR(spline.Evaluate(y, x), a + b * x, 1e-13 * (1.0 + std::abs(a + b * x)))
          << "x = " << x;
    }
  }
}

TEST(NaturalCubicSplineTest, ReproducesLinearFunctionsExactly) {
  ExpectLinearReproduced(kBetaKnots);
  ExpectLinearReproduced(kDampingKnots);
}

template <std::size_t N>
void ExpectNaturalEnds(const std::array<double, N>& knots, std::mt19937* rng) {
  const NaturalCubicSpline<static_cast<int>(N)> spline(knots);
  for (int trial = 0; trial < 10; ++trial) {
    const std::array<double, N> y = RandomData<N>(rng);
    auto f = [&](double x) { return spline.Evaluate(y, x); };
    // Samples strictly inside the end pieces, so the one-sided cubic fit is exact.
    const Eigen::Vector3d left = OneSided(f, knots[0], 1.0, (knots[1] - knots[0]) / 8.0);
    const Eigen::Vector3d right =
        OneSided(f, knots[N - 1], -1.0, (knots[N - 1] - knots[N - 2]) / 8.0);
    // Scale of a second derivative of O(1) data on these knot spacings is O(1e-1).
    EXPECT_NEAR(left(2), 0.0, 1e-10);
    EXPECT_NEAR(right(2), 0.0, 1e-10);
    // And the pieces end on the data.
    EXPECT_NEAR(left(0), y[0], 1e-12);
    EXPECT_NEAR(right(0), y[N - 1], 1e-12);
  }
}

TEST(NaturalCubicSplineTest, SecondDerivativeVanishesAtBothEnds) {
  std::mt19937 rng(2);
  ExpectNaturalEnds(kBetaKnots, &rng);
  ExpectNaturalEnds(kDampingKnots, &rng);
}

template <std::size_t N>
void ExpectC2AtInteriorKnots(const std::array<double, N>& knots, std::mt19937* rng) {
  const NaturalCubicSpline<static_cast<int>(N)> spline(knots);
  double largest_third_derivative_jump = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const std::array<double, N> y = RandomData<N>(rng);
    auto f = [&](double x) { return spline.Evaluate(y, x); };
    for (std::size_t k = 1; k + 1 < N; ++k) {
      SCOPED_TRACE(::testing::Message() << "knot " << knots[k]);
      // Five samples of d fit inside the shorter neighbouring piece.
      const double d = std::min(knots[k] - knots[k - 1], knots[k + 1] - knots[k]) / 8.0;
      const double xk = knots[k];
      const Eigen::Vector3d left = OneSided(f, xk, -1.0, d);
      const Eigen::Vector3d right = OneSided(f, xk, 1.0, d);
      EXPECT_NEAR(left(0), right(0), 1e-12);
      EXPECT_NEAR(left(0), y[k], 1e-12);
      EXPECT_NEAR(left(1), right(1), 1e-11);
      EXPECT_NEAR(left(2), right(2), 1e-9);
      // The third derivative is what a cubic spline may break; seeing it jump shows the
      // one-sided fits really look at different pieces. S'' is linear on a piece.
      const double third_left = (left(2) - OneSided(f, xk - d, -1.0, d)(2)) / d;
      const double third_right = (OneSided(f, xk + d, 1.0, d)(2) - right(2)) / d;
      largest_third_derivative_jump =
          std::max(largest_third_derivative_jump, std::abs(third_left - third_right));
    }
  }
  EXPECT_GT(largest_third_derivative_jump, 1e-3);
}

TEST(NaturalCubicSplineTest, ValueSlopeAndCurvatureContinuousAtInteriorKnots) {
  std::mt19937 rng(3);
  ExpectC2AtInteriorKnots(kBetaKnots, &rng);
  ExpectC2AtInteriorKnots(kDampingKnots, &rng);
}

TEST(NaturalCubicSplineTest, HoldsEdgeValuesOutsideKnots) {
  std::mt19937 rng(4);
  const NaturalCubicSpline<7> spline(kBetaKnots);
  const std::array<double, 7> y = RandomData<7>(&rng);
  // Clamped x is the edge knot exactly, so the value is the edge evaluation bit for bit.
  const double at_first = spline.Evaluate(y, -10.0);
  const double at_last = spline.Evaluate(y, 10.0);
  EXPECT_NEAR(at_first, y.front(), 1e-15);
  EXPECT_NEAR(at_last, y.back(), 1e-15);
  for (double x : {-10.0 - 1e-9, -10.5, -11.0, -100.0, -1e300}) {
    EXPECT_EQ(spline.Evaluate(y, x), at_first) << "x = " << x;
  }
  for (double x : {10.0 + 1e-9, 10.5, 11.0, 100.0, 1e300}) {
    EXPECT_EQ(spline.Evaluate(y, x), at_last) << "x = " << x;
  }
  // Continuous into the clamp.
  EXPECT_NEAR(spline.Evaluate(y, -10.0 + 1e-9), y.front(), 1e-8);
  EXPECT_NEAR(spline.Evaluate(y, 10.0 - 1e-9), y.back(), 1e-8);
}

template <std::size_t N>
void ExpectMatchesReference(const std::array<double, N>& knots, std::mt19937* rng) {
  const NaturalCubicSpline<static_cast<int>(N)> spline(knots);
  std::uniform_real_distribution<double> xdist(knots[0] - 2.0, knots[N - 1] + 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const std::array<double, N> y = RandomData<N>(rng);
    const ReferenceSpline reference({knots.begin(), knots.end()}, {y.begin(), y.end()});
    for (int s = 0; s < 200; ++s) {
      const double x = xdist(*rng);
      ASSERT_NEAR(spline.Evaluate(y, x), reference(x), 1e-12) << "x = " << x;
    }
    // Also at and next to every knot, where interval selection matters.
    for (std::size_t i = 0; i < N; ++i) {
      for (double x : {knots[i] - 1e-9, knots[i], knots[i] + 1e-9}) {
        ASSERT_NEAR(spline.Evaluate(y, x), reference(x), 1e-12) << "x = " << x;
      }
    }
  }
}

TEST(NaturalCubicSplineTest, AgreesWithIndependentThomasAlgorithmSpline) {
  std::mt19937 rng(5);
  ExpectMatchesReference(kBetaKnots, &rng);
  ExpectMatchesReference(kDampingKnots, &rng);
}

TEST(NaturalCubicSplineTest, ReferenceSplineSanity) {
  // y = x^2 on {-1, 0, 1}: M_1 from 2 (1 + 1) M_1 = 6 (1 - (-1)) gives M_1 = 3.
  const ReferenceSpline reference({-1.0, 0.0, 1.0}, {1.0, 0.0, 1.0});
  EXPECT_NEAR(reference.second_derivative(1), 3.0, 1e-15);
  const NaturalCubicSpline<3> spline({-1.0, 0.0, 1.0});
  // S(1/2) = M_1 (1/2)^3 / 6 + (0 - M_1 / 6)(1/2) + 1 (1/2) = 1/16 - 1/4 + 1/2.
  EXPECT_NEAR(spline.Evaluate(std::array<double, 3>{1.0, 0.0, 1.0}, 0.5), 0.3125, 1e-15);
}

using Jet1 = ceres::Jet<double, 1>;

TEST(NaturalCubicSplineTest, JetSlopeInXMatchesCentralDifference) {
  std::mt19937 rng(6);
  const NaturalCubicSpline<11> spline(kDampingKnots);
  std::uniform_real_distribution<double> xdist(0.0, 30.0);
  for (int trial = 0; trial < 20; ++trial) {
    const std::array<double, 11> y = RandomData<11>(&rng);
    for (int s = 0; s < 20; ++s) {
      const double x = xdist(rng);
      const Jet1 out = spline.Evaluate(y, Jet1(x, 0));
      EXPECT_NEAR(out.a, spline.Evaluate(y, x), 1e-15);
      // Step small enough to stay inside one piece almost always; the spline is C2 so
      // crossing a knot costs only O(h^2) anyway.
      const double h = 1e-6;
      const double fd = (spline.Evaluate(y, x + h) - spline.Evaluate(y, x - h)) / (2 * h);
      EXPECT_NEAR(out.v[0], fd, 1e-7) << "x = " << x;
    }
  }
  // Outside the knots the held edge value has zero slope.
  const std::array<double, 11> y = RandomData<11>(&rng);
  EXPECT_EQ(spline.Evaluate(y, Jet1(-1.0, 0)).v[0], 0.0);
  EXPECT_EQ(spline.Evaluate(y, Jet1(31.0, 0)).v[0], 0.0);
}

TEST(NaturalCubicSplineTest, JetDerivativeInDataIsCardinalSpline) {
  std::mt19937 rng(7);
  const NaturalCubicSpline<7> spline(kBetaKnots);
  std::uniform_real_distribution<double> xdist(-12.0, 12.0);
  const std::array<double, 7> y = RandomData<7>(&rng);
  for (int j = 0; j < 7; ++j) {
    // The spline is linear in the data, so d S / d y_j is the spline through e_j.
    std::array<Jet1, 7> y_jet;
    std::array<double, 7> cardinal{};
    for (int i = 0; i < 7; ++i) y_jet[i] = Jet1(y[i]);
    y_jet[j].v[0] = 1.0;
    cardinal[j] = 1.0;
    for (int s = 0; s < 50; ++s) {
      const double x = xdist(rng);
      // x carries no derivative here; it is a Jet because Evaluate returns x's type.
      const Jet1 out = spline.Evaluate(y_jet, Jet1(x));
      EXPECT_NEAR(out.a, spline.Evaluate(y, x), 1e-15);
      EXPECT_NEAR(out.v[0], spline.Evaluate(cardinal, x), 1e-15) << "j = " << j;
    }
    // Cardinal splines: 1 at their own knot, 0 at the others.
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(spline.Evaluate(y_jet, Jet1(kBetaKnots[i])).v[0], i == j ? 1.0 : 0.0,
                  1e-15);
    }
  }
}

TEST(NaturalCubicSplineTest, JetInBothDataAndX) {
  // The Cn,o tensor product feeds Jet data and a Jet abscissa at once: the total
  // derivative is the sum of the partials.
  std::mt19937 rng(8);
  const NaturalCubicSpline<7> spline(kBetaKnots);
  const std::array<double, 7> y = RandomData<7>(&rng);
  std::array<double, 7> cardinal{};
  cardinal[3] = 1.0;
  std::array<Jet1, 7> y_jet;
  for (int i = 0; i < 7; ++i) y_jet[i] = Jet1(y[i]);
  y_jet[3].v[0] = 1.0;
  for (double x : {-7.3, -3.0, -0.4, 0.9, 3.3, 8.8}) {
    const Jet1 out = spline.Evaluate(y_jet, Jet1(x, 0));
    const double dx = spline.Evaluate(y, Jet1(x, 0)).v[0];
    EXPECT_NEAR(out.v[0], dx + spline.Evaluate(cardinal, x), 1e-14) << "x = " << x;
  }
}

}  // namespace
}  // namespace ttc::aero
