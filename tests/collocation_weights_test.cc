// Gauss-Lobatto weights: polynomial exactness and the order of the defects.
#include "src/transcription/collocation_weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace ttc {
namespace {

// Defect of eq. (9) or (10) for a scalar history x(t) with rate f = x' supplied by
// `rate` at the collocation point from the interpolated state, on [t0, t0 + h].
double Defect(const DefectWeights& w, double s_c, const std::function<double(double)>& x,
              const std::function<double(double)>& xdot,
              const std::function<double(double, double)>& rate, double t0, double h) {
  double xs[3], fs[3];
  for (int j = 0; j < 3; ++j) {
    xs[j] = x(t0 + kNodeS[j] * h);
    fs[j] = xdot(t0 + kNodeS[j] * h);
  }
  const HermiteWeights hw = QuinticHermiteWeights(s_c);
  double xc = 0;
  for (int j = 0; j < 3; ++j) xc += hw.value[j] * xs[j] + h * hw.slope[j] * fs[j];
  const double fc = rate(t0 + s_c * h, xc);
  double c = h * w.collocation_rate * fc;
  for (int j = 0; j < 3; ++j) c += w.state[j] * xs[j] + h * w.node_rate[j] * fs[j];
  return c;
}

TEST(CollocationWeights, HermiteQuinticIsExactForDegreeFive) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int degree = 0; degree <= 6; ++degree) {
    double worst = 0;
    for (int trial = 0; trial < 20; ++trial) {
      const double s = 0.5 + 0.5 * u(rng);
      const HermiteWeights w = QuinticHermiteWeights(s);
      double p = 0;
      for (int j = 0; j < 3; ++j) {
        const double sj = kNodeS[j];
        p += w.value[j] * std::pow(sj, degree) +
             w.slope[j] * (degree == 0 ? 0.0 : degree * std::pow(sj, degree - 1));
      }
      worst = std::max(worst, std::abs(p - std::pow(s, degree)));
    }
    if (degree <= 5) {
      EXPECT_LT(worst, 1e-13) << "degree " << degree;
    } else {
      EXPECT_GT(worst, 1e-4) << "degree " << degree;
    }
  }
}

TEST(CollocationWeights, QuarticControlIsExactForDegreeFour) {
  for (int degree = 0; degree <= 5; ++degree) {
    double worst = 0;
    for (double s = -0.1; s <= 1.1; s += 0.05) {
      const std::array<double, 5> w = QuarticControlWeights(s);
      double p = 0;
      for (int j = 0; j < 5; ++j) p += w[j] * std::pow(kControlPointS[j], degree);
      worst = std::max(worst, std::abs(p - std::pow(s, degree)));
    }
    if (degree <= 4) {
      EXPECT_LT(worst, 1e-13) << degree;
    } else {
      EXPECT_GT(worst, 1e-4) << degree;
    }
  }
}

TEST(CollocationWeights, PaperDefectsVanishForQuinticsOnly) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int degree = 0; degree <= 6; ++degree) {
    for (int trial = 0; trial < 10; ++trial) {
      const double c0 = u(rng), c1 = u(rng), t0 = u(rng), h = 0.1 + std::abs(u(rng));
      auto x = [&](double t) { return c0 + c1 * std::pow(t - t0 + 0.3, degree); };
      auto xdot = [&](double t) {
        return degree == 0 ? 0.0 : c1 * degree * std::pow(t - t0 + 0.3, degree - 1);
      };
      // f depends on time only here: f(t, x) = x'(t), the exact rate.
      auto rate = [&](double t, double) { return xdot(t); };
      for (const auto& [w, s] :
           {std::pair{kDefectA, kCollocationA}, std::pair{kDefectB, kCollocationB}}) {
        const double d = Defect(w, s, x, xdot, rate, t0, h);
        if (degree <= 5) {
          EXPECT_NEAR(d, 0.0, 1e-12 * (1 + std::abs(c1))) << "degree " << degree;
        } else {
          EXPECT_GT(std::abs(d), 1e-9) << "degree " << degree;
        }
      }
    }
  }
}

// On x' = -x + sin(t) the exact solution's defect shrinks like h^6: eq. (9) is
// (98 h / 360) (f_a - p'(t_a)) up to the node terms, the Hermite quintic's value error is
// O(h^6) and its slope error O(h^5) at t_a (t_a is not where the error's derivative
// vanishes, s = 1/2 +- 1/sqrt(12)), so the defect is h O(h^5) = O(h^6).
TEST(CollocationWeights, DefectOrderOnASmoothOde) {
  auto x = [](double t) {
    return 0.5 * (std::sin(t) - std::cos(t)) + 2.0 * std::exp(-t);
  };
  auto rate = [](double t, double xv) { return -xv + std::sin(t); };
  auto xdot = [&](double t) { return rate(t, x(t)); };
  double previous = 0;
  // From h = 0.2 (asymptotic) to 0.05; below that the defect (~1e-15) is rounding.
  for (int k = 0; k < 3; ++k) {
    const double h = 0.2 / std::pow(2.0, k);
    const double d = std::abs(Defect(kDefectA, kCollocationA, x, xdot, rate, 0.3, h));
    if (k > 0) {
      const double order = std::log2(previous / d);
      std::cout << "h " << h << " defect " << d << " order " << order << "\n";
      EXPECT_NEAR(order, 6.0, 0.15) << "h " << h;
    }
    previous = d;
  }
}

}  // namespace
}  // namespace ttc
