// The 6DOF equations of motion of the paper, eqs. (1)-(8), with Earth rotation.
//
// State x (13): h, phi, lambda, V, gamma, psi | wx, wy, wz, e1, e2, e3, e4.
// Control u (7, rad): d_bful, d_bfur, d_bfll, d_bflr, d_wfl, d_wfr, d_r.
//   dh/dt      = V sin g                                                          (1)
//   dphi/dt    = V cos g cos psi / r                                              (2)
//   dlambda/dt = V cos g sin psi / (r cos phi)                                    (3)
//   dV/dt      = (Y sin b - D cos b) / m - g sin g
//                + W^2 r cos phi (sin g cos phi - cos g sin phi cos psi)           (4)
//   dg/dt      = (L cos s - D sin b sin s - Y cos b sin s) / (m V) + (V/r - g/V) cos g
//                + 2 W cos phi sin psi + W^2 r / V cos phi (cos g cos phi + sin g sin phi
//                cos psi)  (5)
//   dpsi/dt    = (L sin s + D sin b cos s + Y cos b cos s) / (m V cos g)
//                + V cos g sin psi tan phi / r - 2 W (cos phi cos psi tan g - sin phi)
//                + W^2 r / (V cos g) cos phi sin phi sin psi                       (6)
//   dw/dt      = I^-1 (M - w x I w)                                                (7)
//   de/dt      = 1/2 [w] e                                                         (8)
// with D = -(CX cos a + CZ sin a) qS, L = (CX sin a - CZ cos a) qS, Y = CY qS,
// M = qS (b Cl, c Cm, b Cn), q = rho V^2 / 2 (model.md section 2).
#ifndef TTC_PROBLEMS_HL20_DYNAMICS_H_
#define TTC_PROBLEMS_HL20_DYNAMICS_H_

#include <array>
#include <cmath>

#include "aero/atmosphere.h"
#include "aero/scalar.h"
#include "aero/tm4302.h"
#include "problems/hl20/attitude.h"
#include "problems/hl20/vehicle.h"

namespace ttc::hl20 {

constexpr int kNumTranslationalStates = 6;
constexpr int kNumRotationalStates = 7;
constexpr int kNumStates = kNumTranslationalStates + kNumRotationalStates;
constexpr int kNumControls = aero::kNumSurfaces;

enum StateIndex {
  kH = 0,
  kPhi,
  kLambda,
  kV,
  kGamma,
  kPsi,
  kWx,
  kWy,
  kWz,
  kE1,
  kE2,
  kE3,
  kE4
};

// Everything derived from one state and control on the way to the right-hand side,
// kept so that path constraints and reports use exactly the dynamics' numbers.
template <typename T>
struct FlightCondition {
  T alpha, beta, sigma;  // rad
  T dynamic_pressure;    // Pa
  T drag, lift, side;    // N
  T moment[3];           // N m, body axes
  aero::AeroCoefficients<T> coefficients;
};

template <typename T>
FlightCondition<T> EvaluateFlightCondition(const Vehicle& vehicle, const T* x,
                                           const T* u) {
  using std::cos;
  using std::sin;
  FlightCondition<T> fc;
  const AerodynamicAngles<T> angles = AnglesFromStates(x[kGamma], x[kPsi], x + kE1);
  fc.alpha = angles.alpha;
  fc.beta = angles.beta;
  fc.sigma = angles.sigma;
  std::array<T, aero::kNumSurfaces> deflections_deg;
  for (int i = 0; i < aero::kNumSurfaces; ++i) deflections_deg[i] = u[i] * kDegPerRad;
  const T alpha_deg = fc.alpha * kDegPerRad;
  const T beta_deg = fc.beta * kDegPerRad;
  aero::BodyRates<T> rates{
      x[kWx], x[kWy], x[kWz], x[kV], vehicle.reference_span, vehicle.reference_chord};
  fc.coefficients = aero::BodyCoefficients(alpha_deg, beta_deg, deflections_deg,
                                           vehicle.rate_damping ? &rates : nullptr,
                                           vehicle.abs_smoothing_deg);
  const T rho = aero::Ussa76Density(x[kH]);
  fc.dynamic_pressure = 0.5 * rho * x[kV] * x[kV];
  const T qs = fc.dynamic_pressure * vehicle.reference_area;
  const aero::AeroCoefficients<T>& c = fc.coefficients;
  fc.drag = -(c.cx * cos(fc.alpha) + c.cz * sin(fc.alpha)) * qs;
  fc.lift = (c.cx * sin(fc.alpha) - c.cz * cos(fc.alpha)) * qs;
  fc.side = c.cy * qs;
  fc.moment[0] = qs * vehicle.reference_span * c.cl;
  fc.moment[1] = qs * vehicle.reference_chord * c.cm;
  fc.moment[2] = qs * vehicle.reference_span * c.cn;
  return fc;
}

// Translational right-hand side, eqs. (1)-(6); xdot has 6 entries.
template <typename T>
void TranslationalRates(const Vehicle& vehicle, const T* x, const FlightCondition<T>& fc,
                        T* xdot) {
  using std::cos;
  using std::sin;
  using std::tan;
  const T& v = x[kV];
  const T& g_ang = x[kGamma];
  const T& psi = x[kPsi];
  const T& phi = x[kPhi];
  const T r = kEarthRadius + x[kH];
  const T grav = kEarthMu / (r * r);
  const double m = vehicle.mass;
  const double w = kEarthRate;
  const T sb = sin(fc.beta), cb = cos(fc.beta), ss = sin(fc.sigma), cs = cos(fc.sigma);
  const T sg = sin(g_ang), cg = cos(g_ang), sp = sin(psi), cp = cos(psi);
  const T sphi = sin(phi), cphi = cos(phi);
  xdot[kH] = v * sg;
  xdot[kPhi] = v * cg * cp / r;
  xdot[kLambda] = v * cg * sp / (r * cphi);
  xdot[kV] = (fc.side * sb - fc.drag * cb) / m - grav * sg +
             w * w * r * cphi * (sg * cphi - cg * sphi * cp);
  xdot[kGamma] = (fc.lift * cs - fc.drag * sb * ss - fc.side * cb * ss) / (m * v) +
                 (v / r - grav / v) * cg + 2.0 * w * cphi * sp +
                 w * w * r / v * cphi * (cg * cphi + sg * sphi * cp);
  xdot[kPsi] = (fc.lift * ss + fc.drag * sb * cs + fc.side * cb * cs) / (m * v * cg) +
               v * cg / r * sp * tan(phi) - 2.0 * w * (cphi * cp * tan(g_ang) - sphi) +
               w * w * r / (v * cg) * cphi * sphi * sp;
}

// Rotational right-hand side, eqs. (7)-(8); xdot has 7 entries (wx..e4).
template <typename T>
void RotationalRates(const Vehicle& vehicle, const T* x, const FlightCondition<T>& fc,
                     T* xdot) {
  const T& wx = x[kWx];
  const T& wy = x[kWy];
  const T& wz = x[kWz];
  const double ix = vehicle.ixx, iy = vehicle.iyy, iz = vehicle.izz;
  // w x I w for a diagonal inertia.
  xdot[0] = (fc.moment[0] - (iz - iy) * wy * wz) / ix;
  xdot[1] = (fc.moment[1] - (ix - iz) * wz * wx) / iy;
  xdot[2] = (fc.moment[2] - (iy - ix) * wx * wy) / iz;
  const T& e1 = x[kE1];
  const T& e2 = x[kE2];
  const T& e3 = x[kE3];
  const T& e4 = x[kE4];
  xdot[3] = 0.5 * (wz * e2 - wy * e3 + wx * e4);
  xdot[4] = 0.5 * (-wz * e1 + wx * e3 + wy * e4);
  xdot[5] = 0.5 * (wy * e1 - wx * e2 + wz * e4);
  xdot[6] = 0.5 * (-wx * e1 - wy * e2 - wz * e3);
}

// Full right-hand side f(x, u), 13 entries.
template <typename T>
void StateRates(const Vehicle& vehicle, const T* x, const T* u, T* xdot) {
  const FlightCondition<T> fc = EvaluateFlightCondition(vehicle, x, u);
  TranslationalRates(vehicle, x, fc, xdot);
  RotationalRates(vehicle, x, fc, xdot + kNumTranslationalStates);
}

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_DYNAMICS_H_
