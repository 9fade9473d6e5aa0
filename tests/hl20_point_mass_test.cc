// The point-mass HL-20 problem agrees with the full 6DOF translational equations when
// the 6DOF vehicle flies at beta = 0 with the maximum-lift trim at the same alpha.
#include "problems/hl20/hl20_point_mass.h"

#include <gtest/gtest.h>

#include "problems/hl20/attitude.h"

namespace ttc::hl20 {
namespace {

TEST(Hl20PointMass, MatchesTheFullModelAtTrim) {
  const Hl20Problem full;
  const Hl20PointMassProblem point_mass(full);
  for (double alpha_deg : {2.0, 6.0, 9.0, 13.0, 15.0}) {
    for (double sigma_deg : {-30.0, 0.0, 25.0}) {
      double x[kNumStates] = {2500.0, 0.35, 0.351, 130.0, -0.12, 0.7};
      QuaternionFromAngles(x[kGamma], x[kPsi], alpha_deg * kRadPerDeg, 0.0,
                           sigma_deg * kRadPerDeg, x + kE1);
      x[kWx] = x[kWy] = x[kWz] = 0.0;
      const TrimResult trim = MaximumLiftPitchTrim(alpha_deg);
      double u[kNumControls];
      for (int k = 0; k < kNumControls; ++k) u[k] = trim.deflections_deg[k] * kRadPerDeg;
      double f_full[kNumStates];
      full.Rates(x, u, 0.0, f_full);
      const double u_pm[2] = {alpha_deg * kRadPerDeg, sigma_deg * kRadPerDeg};
      double f_pm[kNumTranslationalStates];
      point_mass.Rates(x, u_pm, 0.0, f_pm);
      for (int k = 0; k < kNumTranslationalStates; ++k) {
        // The polar is a spline through the trim at whole degrees: exact at those alphas.
        EXPECT_NEAR(f_pm[k], f_full[k], 1e-9 * (1 + std::abs(f_full[k])))
            << "alpha " << alpha_deg << " sigma " << sigma_deg << " state " << k;
      }
    }
  }
}

TEST(Hl20PointMass, KeepsTheTranslationalPartOfTheSpec) {
  const Hl20Problem full;
  const Hl20PointMassProblem point_mass(full);
  const ProblemSpec& s = point_mass.spec();
  ASSERT_EQ(s.groups.size(), 1u);
  EXPECT_EQ(s.groups[0].states.size(), 6u);
  EXPECT_EQ(s.initial_conditions.size(), 3u);
  EXPECT_EQ(s.final_conditions.size(), 4u);
  EXPECT_EQ(s.controls.size(), 2u);
  EXPECT_EQ(s.path_constraints.size(), 1u);
  EXPECT_EQ(s.path_constraints[0].name, "gamma_rate");
}

}  // namespace
}  // namespace ttc::hl20
