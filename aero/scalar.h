// Small helpers that let the model's templates run on double and on ceres::Jet
// without depending on Ceres: the Jet type is only touched through its `.a` member
// and through the math functions found by argument-dependent lookup.
#ifndef TTC_AERO_SCALAR_H_
#define TTC_AERO_SCALAR_H_

#include <cmath>

namespace ttc {

// Numeric value of a scalar (the value part of a Jet), for branching only.
inline double ValueOf(double x) { return x; }
template <typename J>
double ValueOf(const J& x) {
  return ValueOf(x.a);
}

// Clamps x into [lo, hi]; outside the interval the result is the constant edge, so
// its derivative there is zero (the model holds edge values, model.md section 4).
template <typename T>
T Clamp(const T& x, double lo, double hi) {
  if (ValueOf(x) < lo) return T(lo);
  if (ValueOf(x) > hi) return T(hi);
  return x;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kRadPerDeg = kPi / 180.0;

}  // namespace ttc

#endif  // TTC_AERO_SCALAR_H_
