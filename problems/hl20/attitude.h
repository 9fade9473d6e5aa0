// Attitude conventions of model.md section 3.
//
// The quaternion e = (e1, e2, e3, e4), e4 scalar, gives the body attitude relative to
// local North-East-Down. Its attitude matrix (NED components -> body components) is
//   A(e) = (e4^2 - |ev|^2) I + 2 ev ev^T - 2 e4 [ev x],  evaluated at e / |e|,
// which is the convention that makes the paper's eq. (8), de/dt = 1/2 [omega] e, right.
// Velocity in NED is V (cos g cos psi, cos g sin psi, -sin g); (u, v, w) = A v_NED;
// alpha = atan2(w, u), beta = asin(v / V); bank from C_wn = R3(beta) R2(-alpha) A, where
// C_wn = R1(sigma) R2(gamma) R3(psi), so sigma = atan2(C_wn[1][2], C_wn[2][2]).
#ifndef TTC_PROBLEMS_HL20_ATTITUDE_H_
#define TTC_PROBLEMS_HL20_ATTITUDE_H_

#include <Eigen/Core>
#include <cmath>
#include <tuple>

#include "aero/scalar.h"

namespace ttc::hl20 {

template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

// Elementary frame rotations of model.md section 3 (passive, right-handed).
template <typename T>
Mat3<T> R1(const T& t) {
  using std::cos;
  using std::sin;
  Mat3<T> m;
  m << T(1), T(0), T(0), T(0), cos(t), sin(t), T(0), -sin(t), cos(t);
  return m;
}
template <typename T>
Mat3<T> R2(const T& t) {
  using std::cos;
  using std::sin;
  Mat3<T> m;
  m << cos(t), T(0), -sin(t), T(0), T(1), T(0), sin(t), T(0), cos(t);
  return m;
}
template <typename T>
Mat3<T> R3(const T& t) {
  using std::cos;
  using std::sin;
  Mat3<T> m;
  m << cos(t), sin(t), T(0), -sin(t), cos(t), T(0), T(0), T(0), T(1);
  return m;
}

// A(e / |e|), e = (e1, e2, e3, e4) with e4 scalar.
template <typename T>
Mat3<T> AttitudeMatrix(const T* e) {
  using std::sqrt;
  const T norm = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]);
  const T q1 = e[0] / norm, q2 = e[1] / norm, q3 = e[2] / norm, q4 = e[3] / norm;
  Mat3<T> a;
  a(0, 0) = q4 * q4 + q1 * q1 - q2 * q2 - q3 * q3;
  a(0, 1) = T(2) * (q1 * q2 + q3 * q4);
  a(0, 2) = T(2) * (q1 * q3 - q2 * q4);
  a(1, 0) = T(2) * (q1 * q2 - q3 * q4);
  a(1, 1) = q4 * q4 - q1 * q1 + q2 * q2 - q3 * q3;
  a(1, 2) = T(2) * (q2 * q3 + q1 * q4);
  a(2, 0) = T(2) * (q1 * q3 + q2 * q4);
  a(2, 1) = T(2) * (q2 * q3 - q1 * q4);
  a(2, 2) = q4 * q4 - q1 * q1 - q2 * q2 + q3 * q3;
  return a;
}

// Unit quaternion (e1, e2, e3, e4) of an attitude matrix, Shepperd's method (chooses
// the largest pivot, so it is accurate for every attitude). e4 >= 0 is chosen.
inline void QuaternionFromAttitudeMatrix(const Mat3<double>& a, double* e) {
  const double trace = a.trace();
  const double p[4] = {1 + 2 * a(0, 0) - trace, 1 + 2 * a(1, 1) - trace,
                       1 + 2 * a(2, 2) - trace, 1 + trace};  // 4 e_i^2
  int k = 0;
  for (int i = 1; i < 4; ++i)
    if (p[i] > p[k]) k = i;
  const double s = std::sqrt(p[k]);  // 2 |e_k|
  double q[4];
  q[k] = 0.5 * s;
  // Off-diagonal sums and differences of A for this convention.
  const double e4e1 = (a(1, 2) - a(2, 1)) / 4, e4e2 = (a(2, 0) - a(0, 2)) / 4,
               e4e3 = (a(0, 1) - a(1, 0)) / 4;
  const double e1e2 = (a(0, 1) + a(1, 0)) / 4, e1e3 = (a(0, 2) + a(2, 0)) / 4,
               e2e3 = (a(1, 2) + a(2, 1)) / 4;
  switch (k) {
    case 0:
      q[1] = e1e2 / q[0];
      q[2] = e1e3 / q[0];
      q[3] = e4e1 / q[0];
      break;
    case 1:
      q[0] = e1e2 / q[1];
      q[2] = e2e3 / q[1];
      q[3] = e4e2 / q[1];
      break;
    case 2:
      q[0] = e1e3 / q[2];
      q[1] = e2e3 / q[2];
      q[3] = e4e3 / q[2];
      break;
    default:
      q[0] = e4e1 / q[3];
      q[1] = e4e2 / q[3];
      q[2] = e4e3 / q[3];
      break;
  }
  const double sign = q[3] < 0 ? -1.0 : 1.0;
  for (int i = 0; i < 4; ++i) e[i] = sign * q[i];
}

// Aerodynamic angles (rad) from flight-path angles and the quaternion.
template <typename T>
struct AerodynamicAngles {
  T alpha, beta, sigma;
  auto Tie() { return std::tie(alpha, beta, sigma); }
  auto Tie() const { return std::tie(alpha, beta, sigma); }
};

namespace internal {
template <typename T>
AerodynamicAngles<T> AnglesFromStatesAt(const T& gamma, const T& psi, const T* e) {
  using std::asin;
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Mat3<T> a = AttitudeMatrix(e);
  const Vec3<T> v_ned(cos(gamma) * cos(psi), cos(gamma) * sin(psi), -sin(gamma));
  const Vec3<T> v_body = a * v_ned;  // unit speed
  AerodynamicAngles<T> out;
  out.alpha = atan2(v_body(2), v_body(0));
  out.beta = asin(v_body(1));
  const Mat3<T> c_wn = R3(out.beta) * R2(T(-out.alpha)) * a;
  out.sigma = atan2(c_wn(1, 2), c_wn(2, 2));
  return out;
}
}  // namespace internal

// For a Jet argument, evaluated on a Jet over its own 6 inputs and carried to the
// caller's width by the chain rule (aero/scalar.h's NarrowJet): the same values as the
// wide evaluation, the derivatives to rounding, at a quarter of the width (the rates'
// local Jets are 24 wide).
template <typename T>
AerodynamicAngles<T> AnglesFromStates(const T& gamma, const T& psi, const T* e) {
  if constexpr (NarrowJet<T, 6>::kIsJet) {
    using Six = typename NarrowJet<T, 6>::type;
    const Six e6[4] = {Six(e[0].a, 2), Six(e[1].a, 3), Six(e[2].a, 4), Six(e[3].a, 5)};
    const AerodynamicAngles<Six> n =
        internal::AnglesFromStatesAt(Six(gamma.a, 0), Six(psi.a, 1), e6);
    AerodynamicAngles<T> out;
    LiftMembers(n, &out, gamma, psi, e[0], e[1], e[2], e[3]);
    return out;
  } else {
    return internal::AnglesFromStatesAt(gamma, psi, e);
  }
}

// The quaternion of the attitude with the given flight-path and aerodynamic angles:
// A = C_bw C_wn with C_bw = (R3(beta) R2(-alpha))^T and C_wn = R1(sigma) R2(gamma)
// R3(psi).
inline void QuaternionFromAngles(double gamma, double psi, double alpha, double beta,
                                 double sigma, double* e) {
  const Mat3<double> c_wn = R1(sigma) * R2(gamma) * R3(psi);
  const Mat3<double> c_wb = R3(beta) * R2(-alpha);
  QuaternionFromAttitudeMatrix(c_wb.transpose() * c_wn, e);
}

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_ATTITUDE_H_
