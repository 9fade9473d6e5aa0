// Maximum-lift pitch trim and the touchdown-velocity floor (model.md section 5).
#include "problems/hl20/trim.h"

#include <gtest/gtest.h>

#include <random>

#include "aero/atmosphere.h"
#include "problems/hl20/dynamics.h"

namespace ttc {
namespace {

TEST(Trim, FloorAtFifteenDegreesIsPhysical) {
  const TrimResult t = MaximumLiftPitchTrim(15.0);
  ASSERT_TRUE(t.feasible);
  EXPECT_GT(t.touchdown_floor_mps, 95.0);
  EXPECT_LT(t.touchdown_floor_mps, 110.0);
  // The paper's 105.2 m/s touchdown cannot beat the floor.
  EXPECT_LT(t.touchdown_floor_mps, 105.2);
}

TEST(Trim, PitchingMomentIsZeroAndBoundsHold) {
  const ControlBoundsDeg bounds;
  for (double alpha : {0.0, 5.0, 10.0, 15.0, 20.0}) {
    const TrimResult t = MaximumLiftPitchTrim(alpha);
    ASSERT_TRUE(t.feasible) << alpha;
    EXPECT_NEAR(t.coefficients.cm, 0.0, 1e-12) << alpha;
    const aero::AeroCoefficients<double> c =
        aero::BodyCoefficients(alpha, 0.0, t.deflections_deg);
    EXPECT_NEAR(c.cm, 0.0, 1e-12) << alpha;
    for (int i = 0; i < aero::kNumSurfaces; ++i) {
      EXPECT_GE(t.deflections_deg[i], bounds.lower[i]) << alpha;
      EXPECT_LE(t.deflections_deg[i], bounds.upper[i]) << alpha;
    }
    // CL and CD from the body-axis coefficients, independently of trim.cc.
    const double a = alpha * kRadPerDeg;
    EXPECT_NEAR(t.cl, c.cx * std::sin(a) - c.cz * std::cos(a), 1e-14);
    EXPECT_NEAR(t.cd, -(c.cx * std::cos(a) + c.cz * std::sin(a)), 1e-14);
  }
}

TEST(Trim, FloorFormula) {
  const TrimResult t = MaximumLiftPitchTrim(15.0);
  const hl20::Vehicle v;
  const double g0 = 3.986004418e14 / (6378137.0 * 6378137.0);
  const double rho0 = 101325.0 / (287.053 * 288.15);
  EXPECT_NEAR(t.touchdown_floor_mps,
              std::sqrt(2 * v.mass * g0 / (rho0 * 286.45 * 0.3048 * 0.3048 * t.cl)),
              1e-9);
}

// No symmetric trimmed setting found by random search lifts more than the trim does.
TEST(Trim, NoRandomTrimmedSettingBeatsIt) {
  const double alpha = 15.0;
  const TrimResult best = MaximumLiftPitchTrim(alpha);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lower_flap(0, 60), upper_flap(-60, 0);
  const double a = alpha * kRadPerDeg;
  int trimmed = 0;
  for (int i = 0; i < 20000; ++i) {
    const double dfp = lower_flap(rng), dfm = upper_flap(rng);
    // Cm is affine in the elevator: two evaluations give the trimming de.
    auto cm_at = [&](double de) {
      return aero::BodyCoefficients(alpha, 0.0, {dfm, dfm, dfp, dfp, de, de, 0.0}).cm;
    };
    const double cm0 = cm_at(0), slope = cm_at(1) - cm0;
    const double de = -cm0 / slope;
    if (de < -30 || de > 30) continue;
    ++trimmed;
    const auto c = aero::BodyCoefficients(alpha, 0.0, {dfm, dfm, dfp, dfp, de, de, 0.0});
    EXPECT_LE(c.cx * std::sin(a) - c.cz * std::cos(a), best.cl + 1e-12);
  }
  EXPECT_GT(trimmed, 100);
}

}  // namespace
}  // namespace ttc
