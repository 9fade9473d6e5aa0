// HL-20 vehicle and Earth constants (paper section III; model.md section 1).
#ifndef TTC_PROBLEMS_HL20_VEHICLE_H_
#define TTC_PROBLEMS_HL20_VEHICLE_H_

#include <sstream>
#include <string>

#include "aero/tm4302.h"

namespace ttc::hl20 {

constexpr double kEarthMu = 3.986004418e14;  // m^3/s^2
constexpr double kEarthRadius = 6378137.0;   // m
constexpr double kEarthRate = 7.2921159e-5;  // rad/s

struct Vehicle {
  double mass = 8664.0;  // kg
  double ixx = 10185.0;  // kg m^2; products of inertia are zero
  double iyy = 45547.0;
  double izz = 48327.0;
  double reference_area = aero::tm4302::kReferenceArea;
  double reference_chord = aero::tm4302::kReferenceChord;  // pitch
  double reference_span = aero::tm4302::kReferenceSpan;    // roll and yaw
  bool rate_damping = false;  // Table A11 terms; off by default (model.md section 4)
  // 0: TM-4302's |x| (kinks at 0 in |beta|, |d_a|, |d_df|, |d_r|). > 0: those replaced by
  // sqrt(x^2 + e^2) - e, e in degrees: a different, smooth model, off by up to e degrees
  // of deflection, for comparing solvers that need second derivatives (IPOPT). The
  // solution file names it in model.aero.
  double abs_smoothing_deg = 0;

  std::string AeroModelName() const {
    if (abs_smoothing_deg <= 0) return "NASA TM-4302";
    std::ostringstream s;
    s << "NASA TM-4302 with |x| smoothed to sqrt(x^2 + e^2) - e, e = "
      << abs_smoothing_deg << " deg";
    return s.str();
  }
};

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_VEHICLE_H_
