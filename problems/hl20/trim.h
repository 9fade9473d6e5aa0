// Pitch trim for maximum lift at a given angle of attack (beta = 0, no rates), and the
// touchdown-velocity floor of model.md section 5.
#ifndef TTC_PROBLEMS_HL20_TRIM_H_
#define TTC_PROBLEMS_HL20_TRIM_H_

#include <array>
#include <string>

#include "aero/tm4302.h"
#include "problems/hl20/vehicle.h"

namespace ttc {

// Control bounds of the paper, degrees, in Surface order.
struct ControlBoundsDeg {
  std::array<double, aero::kNumSurfaces> lower = {-60, -60, 0, 0, -30, -30, -30};
  std::array<double, aero::kNumSurfaces> upper = {0, 0, 60, 60, 30, 30, 30};
};

struct TrimResult {
  bool feasible = false;  // false when no setting in the bounds zeroes Cm
  double alpha_deg = 0;
  std::array<double, aero::kNumSurfaces> deflections_deg{};
  aero::AeroCoefficients<double> coefficients{};
  double cl = 0, cd = 0;
  double touchdown_floor_mps = 0;  // sqrt(2 m g0 / (rho0 S CL))
};

// Maximizes CL subject to Cm = 0 over symmetric deflections (left = right for each
// surface pair, rudder 0). At beta = 0 CL and Cm are then linear in the three pitch-plane
// combinations de, df+, df- with box bounds, so the optimum of this linear program lies
// where at most one of them is strictly inside its bounds: the candidates are enumerated
// exactly. Asymmetric settings are excluded because they produce rolling and yawing
// moments that pitch trim alone does not cancel.
TrimResult MaximumLiftPitchTrim(double alpha_deg, const hl20::Vehicle& vehicle = {},
                                const ControlBoundsDeg& bounds = {});

}  // namespace ttc

#endif  // TTC_PROBLEMS_HL20_TRIM_H_
