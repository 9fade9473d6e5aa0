#include "problems/hl20/trim.h"

#include <algorithm>
#include <cmath>

#include "aero/atmosphere.h"
#include "problems/hl20/dynamics.h"

namespace ttc {
namespace {

// The three symmetric combinations and their bounds, derived from the surface bounds.
struct Combination {
  double lower, upper;
};

std::array<double, aero::kNumSurfaces> SurfacesFromCombinations(double de, double dfp,
                                                                double dfm) {
  std::array<double, aero::kNumSurfaces> d{};
  d[aero::kBfUl] = d[aero::kBfUr] = dfm;
  d[aero::kBfLl] = d[aero::kBfLr] = dfp;
  d[aero::kWfL] = d[aero::kWfR] = de;
  d[aero::kRudder] = 0.0;
  return d;
}

double LiftCoefficient(const aero::AeroCoefficients<double>& c, double alpha_rad) {
  return c.cx * std::sin(alpha_rad) - c.cz * std::cos(alpha_rad);
}
double DragCoefficient(const aero::AeroCoefficients<double>& c, double alpha_rad) {
  return -(c.cx * std::cos(alpha_rad) + c.cz * std::sin(alpha_rad));
}

}  // namespace

TrimResult MaximumLiftPitchTrim(double alpha_deg, const hl20::Vehicle& vehicle,
                                const ControlBoundsDeg& bounds) {
  const double alpha = alpha_deg * kRadPerDeg;
  const Combination range[3] = {
      {std::max(bounds.lower[aero::kWfL], bounds.lower[aero::kWfR]),
       std::min(bounds.upper[aero::kWfL], bounds.upper[aero::kWfR])},
      {std::max(bounds.lower[aero::kBfLl], bounds.lower[aero::kBfLr]),
       std::min(bounds.upper[aero::kBfLl], bounds.upper[aero::kBfLr])},
      {std::max(bounds.lower[aero::kBfUl], bounds.lower[aero::kBfUr]),
       std::min(bounds.upper[aero::kBfUl], bounds.upper[aero::kBfUr])}};

  auto evaluate = [&](const std::array<double, 3>& v) {
    return aero::BodyCoefficients(alpha_deg, 0.0,
                                  SurfacesFromCombinations(v[0], v[1], v[2]));
  };
  // CL and Cm are affine in (de, df+, df-): recover base values and slopes exactly.
  const std::array<double, 3> zero = {0, 0, 0};
  const aero::AeroCoefficients<double> c0 = evaluate(zero);
  double cl_slope[3], cm_slope[3];
  for (int k = 0; k < 3; ++k) {
    std::array<double, 3> unit = zero;
    unit[k] = 1.0;
    const aero::AeroCoefficients<double> ck = evaluate(unit);
    cl_slope[k] = LiftCoefficient(ck, alpha) - LiftCoefficient(c0, alpha);
    cm_slope[k] = ck.cm - c0.cm;
  }

  TrimResult best;
  best.alpha_deg = alpha_deg;
  double best_cl = -1e300;
  std::array<double, 3> best_v{};
  int best_free = -1;
  for (int free = 0; free < 3; ++free) {
    if (cm_slope[free] == 0.0) continue;
    for (int corner = 0; corner < 4; ++corner) {
      std::array<double, 3> v{};
      double cm_rest = c0.cm;
      for (int k = 0, bit = 0; k < 3; ++k) {
        if (k == free) continue;
        v[k] = (corner >> bit++) & 1 ? range[k].upper : range[k].lower;
        cm_rest += cm_slope[k] * v[k];
      }
      v[free] = -cm_rest / cm_slope[free];
      if (v[free] < range[free].lower || v[free] > range[free].upper) continue;
      const aero::AeroCoefficients<double> c = evaluate(v);
      const double cl = LiftCoefficient(c, alpha);
      if (cl > best_cl) {
        best_cl = cl;
        best.feasible = true;
        best_v = v;
        best_free = free;
      }
    }
  }
  if (!best.feasible) return best;
  // Polish: Newton steps on the free combination remove the rounding left by the affine
  // reconstruction, so that the trimmed Cm is zero to machine precision.
  for (int iteration = 0; iteration < 3; ++iteration) {
    const double cm = evaluate(best_v).cm;
    if (cm == 0.0) break;
    best_v[best_free] = std::clamp(best_v[best_free] - cm / cm_slope[best_free],
                                   range[best_free].lower, range[best_free].upper);
  }
  best.deflections_deg = SurfacesFromCombinations(best_v[0], best_v[1], best_v[2]);
  best.coefficients = evaluate(best_v);
  best.cl = LiftCoefficient(best.coefficients, alpha);
  best.cd = DragCoefficient(best.coefficients, alpha);
  const double rho0 = aero::Ussa76Density(0.0);
  const double g0 = hl20::kEarthMu / (hl20::kEarthRadius * hl20::kEarthRadius);
  best.touchdown_floor_mps =
      std::sqrt(2.0 * vehicle.mass * g0 / (rho0 * vehicle.reference_area * best.cl));
  return best;
}

}  // namespace ttc
