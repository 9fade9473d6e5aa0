// TrajectoryEvaluator's fused Jet updates against the Jet expressions they replace, and
// the cached chain rule against the plain one: bit for bit, on random and special values.
#include "src/transcription/trajectory_evaluator.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

namespace ttc {
namespace {

using J = ceres::Jet<double, 104>;

bool SameBits(const J& x, const J& y) {
  if (std::memcmp(&x.a, &y.a, sizeof x.a) != 0) return false;
  for (int e = 0; e < 104; ++e) {
    if (std::memcmp(&x.v[e], &y.v[e], sizeof x.v[e]) != 0) return false;
  }
  return true;
}

J RandomJet(std::mt19937* rng, double zero_fraction) {
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  J x(normal(*rng));
  for (int e = 0; e < 104; ++e)
    x.v[e] = uniform(*rng) < zero_fraction ? 0.0 : normal(*rng);
  return x;
}

TEST(TrajectoryEvaluator, FusedUpdatesAreTheJetExpressionsBitForBit) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const double zeros = trial % 3 == 0 ? 0.9 : 0.0;
    const J xj = RandomJet(&rng, zeros), h = RandomJet(&rng, zeros),
            fj = RandomJet(&rng, zeros);
    J x = trial % 2 ? RandomJet(&rng, zeros) : J(0.0);
    // Weights as in the Hermite and quartic bases: some exactly 0 or 1, some signed.
    const double value = trial % 5 == 0 ? 0.0 : normal(rng);
    const double slope = trial % 7 == 0 ? -0.0 : normal(rng);
    J expected = x, actual = x;
    expected += value * xj + h * (slope * fj);
    AddHermiteTerm(value, xj, h, slope, fj, &actual);
    ASSERT_TRUE(SameBits(expected, actual)) << trial;
    expected = x;
    actual = x;
    expected += value * xj;
    AddScaled(value, xj, &actual);
    ASSERT_TRUE(SameBits(expected, actual)) << trial;
  }
}

// y = (x0 x1, sin x2, x0 / x1, 3 x2 + x3): zero and nonzero local derivatives.
struct Toy {
  template <typename T>
  void operator()(const T* x, T* y) const {
    using std::sin;
    y[0] = x[0] * x[1];
    y[1] = sin(x[2]);
    y[2] = x[0] / x[1];
    y[3] = 3.0 * x[2] + x[3];
  }
};

TEST(TrajectoryEvaluator, CachedChainRuleIsLocalChainRuleBitForBit) {
  std::mt19937 rng(11);
  LocalDerivativeCache cache(1000);
  for (int trial = 0; trial < 200; ++trial) {
    J in[4];
    for (J& x : in) x = RandomJet(&rng, trial % 2 ? 0.95 : 0.3);
    if (trial % 4 == 0) in[1].a = 0.0;  // y[2] and its derivatives are non-finite
    if (trial % 8 == 0) in[2].v.setZero();
    J expected[4], first[4], second[4];
    LocalChainRule(Toy{}, in, 4, expected, 4);
    CachedLocalChainRule(&cache, 0, Toy{}, in, 4, first, 4);   // computes and stores
    CachedLocalChainRule(&cache, 0, Toy{}, in, 4, second, 4);  // from the entry
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(SameBits(expected[i], first[i])) << trial << " " << i;
      ASSERT_TRUE(SameBits(expected[i], second[i])) << trial << " " << i;
    }
  }
  EXPECT_EQ(cache.stats().hits, 200u);
}

// 21 inputs, the last one ("t") unused: a time-invariant function of the first 20.
struct IgnoresLastInput {
  template <typename T>
  void operator()(const T* x, T* y) const {
    using std::cos;
    using std::sin;
    for (int i = 0; i < 20; ++i)
      y[i] = sin(x[i]) * x[(i + 1) % 20] + cos(x[(i + 7) % 20]);
  }
};

TEST(TrajectoryEvaluator, NarrowLocalJetsWithoutTimeAreTheFullWidthBitForBit) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 50; ++trial) {
    J in[21];
    for (J& x : in) x = RandomJet(&rng, trial % 2 ? 0.95 : 0.3);
    J expected[20], narrow[20];
    LocalChainRule(IgnoresLastInput{}, in, 21, expected, 20);  // 24-wide, t included
    LocalDerivativeCache cache(100);
    CachedLocalChainRule(&cache, 0, IgnoresLastInput{}, in, 21, narrow, 20,
                         /*n_differentiated=*/20);
    for (int i = 0; i < 20; ++i)
      ASSERT_TRUE(SameBits(expected[i], narrow[i])) << trial << " " << i;
  }
}

struct UsesTime {
  template <typename T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] * x[20];
  }
};

// Without the trait, time is differentiated: its derivative reaches the outer Jet.
TEST(TrajectoryEvaluator, TimeIsDifferentiatedUnlessDeclaredInvariant) {
  J in[21];
  for (int k = 0; k < 21; ++k) in[k] = J(1.0 + k, k);
  J out[1];
  LocalDerivativeCache cache(10);
  CachedLocalChainRule(&cache, 0, UsesTime{}, in, 21, out, 1);
  EXPECT_EQ(out[0].v[0], 21.0);
  EXPECT_EQ(out[0].v[20], 1.0);
}

struct NoTrait {};
struct Invariant {
  static constexpr bool kTimeInvariant = true;
};
struct Variant {
  static constexpr bool kTimeInvariant = false;
};
static_assert(!IsTimeInvariant<NoTrait>::value, "absent means time-dependent");
static_assert(IsTimeInvariant<Invariant>::value, "declared");
static_assert(!IsTimeInvariant<Variant>::value, "declared false");
static_assert(IsTimeInvariant<WithSpec<Invariant>>::value, "WithSpec forwards it");
static_assert(!IsTimeInvariant<WithSpec<NoTrait>>::value, "WithSpec forwards it");
static_assert(DifferentiatedLocalInputs<Invariant>(13, 7) == 20, "t is left out");
static_assert(DifferentiatedLocalInputs<NoTrait>(13, 7) == 21, "t is differentiated");

}  // namespace
}  // namespace ttc
