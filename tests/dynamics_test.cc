// The 6DOF right-hand side (paper eqs. 1-8, model.md section 2) and the TM-4302
// coefficient build-up: autodiff Jacobians against Ridders finite differences, torque-
// free rigid-body invariants with an independent integrator, and the kinematic rows.
#include "problems/hl20/dynamics.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "aero/tm4302.h"
#include "problems/hl20/attitude.h"
#include "problems/hl20/vehicle.h"

namespace ttc::hl20 {
namespace {

constexpr double kDeg = kRadPerDeg;

// ---------------------------------------------------------------------------------------
// a. Derivatives.
//
// Numerical reference: GradientChecker differentiates with Ridders' extrapolation. For
// parameter x_j its first (largest) step is delta * 2^(n/2), delta = max(r |x_j|, r),
// n = max_num_ridders_extrapolations, and then it halves n - 1 times. Ceres' default
// r = 1e-2 (first step 0.32 max(|x_j|, 1): tens of degrees in psi or alpha) would cross
// the places where the model is only C0 in slope: the smoothed |d| and |beta| kinks, the
// alpha = 1.84 deg hold of Tables A6/A10 and, with rate damping, the alpha = 0 edge of
// Table A11. (Spline knots are C2: a stencil across one costs only O(h^2) in the first,
// coarsest Ridders levels and nothing once the steps are inside a piece.)
//
// Here n = 10 and r = 1e-5: the first step is 3.2e-4 max(|x_j|, 1), which moves any
// angle of StateRates by at most ~0.07 deg (|d alpha / d e_i| <= ~4 rad per unit of e_i,
// |d beta / d psi| <= 1 with psi <= pi, deflections <= 1.05 rad) and BodyCoefficients'
// alpha_deg by <= 6.4e-3 deg at 20 deg. So random points keep kKinkMarginDeg = 0.2 deg
// from every kink (wider than the 1e-2 deg the smoothing needs, because of the stencil),
// and the hold at 1.84 deg is probed 0.1 deg and more away. Near the A11 edge
// (damping on, alpha within 1e-3 deg of 0) StateRates gets n = 4, r = 1e-7 instead:
// first step 4e-7, <= 1e-4 deg of alpha, so the 5e-4 deg the point keeps is not crossed.
// (For the parameter shifts that keep rounding small, see StateRatesFunctor.)
//
// Tolerance: with these steps Ridders agrees with the Jets to <= ~1.5e-7 relative in
// every entry at every point (the worst is printed below; checked over several seeds).
// 1e-6 is the tightest round figure that leaves a good margin above that, and is far
// below what a real mistake gives (a wrong sign, factor or missed term is an O(1)
// relative error in some entry).
constexpr double kRelativePrecision = 1e-6;
constexpr double kKinkMarginDeg = 0.2;

struct RiddersSteps {
  double relative_step;
  int extrapolations;
};
constexpr RiddersSteps kDefaultSteps = {1e-5, 10};
constexpr RiddersSteps kFineSteps = {1e-7, 4};

ceres::NumericDiffOptions RiddersOptions(const RiddersSteps& steps) {
  ceres::NumericDiffOptions options;
  options.ridders_relative_initial_step_size = steps.relative_step;
  options.max_num_ridders_extrapolations = steps.extrapolations;
  return options;
}

// Fixed body rates for the coefficient functor's damping terms.
constexpr double kP = 0.04, kQ = -0.03, kR = 0.05, kAirspeed = 140.0;  // rad/s, m/s

struct BodyCoefficientsFunctor {
  bool with_rates;
  template <typename T>
  bool operator()(const T* alpha_deg, const T* beta_deg, const T* deflections_deg,
                  T* c) const {
    std::array<T, aero::kNumSurfaces> d;
    for (int i = 0; i < aero::kNumSurfaces; ++i) d[i] = deflections_deg[i];
    const aero::BodyRates<T> rates{T(kP),
                                   T(kQ),
                                   T(kR),
                                   T(kAirspeed),
                                   aero::tm4302::kReferenceSpan,
                                   aero::tm4302::kReferenceChord};
    const aero::AeroCoefficients<T> out = aero::BodyCoefficients(
        alpha_deg[0], beta_deg[0], d, with_rates ? &rates : nullptr);
    c[0] = out.cx;
    c[1] = out.cy;
    c[2] = out.cz;
    c[3] = out.cl;
    c[4] = out.cm;
    c[5] = out.cn;
    return true;
  }
};

// StateRates of shifted parameters x' = x + x_shift, u' = u + u_shift. The shift is a
// test-side change of variables with unit Jacobian, so the Jacobian under test is
// unchanged; it only sets the size of the finite-difference steps, which are relative
// to max(|x'|, 1):
//  - h always enters shifted by R, i.e. as the geocentric radius r. Altitude enters the
//    kinematic rows through r only, at relative scale 1 / r per metre, so a step
//    relative to h (1e-3 m at h = 100 m) resolves d/dh of, say, dlambda/dt to only
//    ~eps r / step ~ 1e-6. Relative to r the step is ~60 m, which the density (scale
//    height ~9 km) and Ridders' extrapolation take in stride.
//  - The body rates are shifted so that their step is ~1e-3 rad/s. They enter only
//    quadratically (gyroscopic terms) and linearly (damping), and move neither an angle
//    nor a kink, so a large step costs nothing, while the natural step (~1e-5 rad/s)
//    lets rounding of dw/dt (~10 rad/s^2) swamp a gyroscopic entry (Iz - Iy) wz / Ix
//    when a random wz is small.
//  - With the fine steps near the A11 edge, the other parameters that cannot move alpha
//    (phi, lambda, V, the controls) are shifted too, so their steps stay as large as
//    with the default steps and rounding does not swamp small entries of their columns.
//  Shifts are exact to an ulp of the shifted value, ~1e-9 of the step or less.
struct StateRatesFunctor {
  Vehicle vehicle;
  std::array<double, kNumStates> x_shift{};
  std::array<double, kNumControls> u_shift{};
  template <typename T>
  bool operator()(const T* xs, const T* us, T* xdot) const {
    T x[kNumStates], u[kNumControls];
    for (int i = 0; i < kNumStates; ++i) x[i] = xs[i] - x_shift[i];
    for (int i = 0; i < kNumControls; ++i) u[i] = us[i] - u_shift[i];
    StateRates(vehicle, x, u, xdot);
    return true;
  }
};

using CoefficientsCost = ceres::AutoDiffCostFunction<BodyCoefficientsFunctor, 6, 1, 1, 7>;
using StateRatesCost =
    ceres::AutoDiffCostFunction<StateRatesFunctor, kNumStates, kNumStates, kNumControls>;

double Uniform(std::mt19937* rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(*rng);
}

// Control bounds of the paper, deg: upper body flaps up only, lower down only.
std::array<double, kNumControls> RandomDeflectionsDeg(std::mt19937* rng) {
  return {Uniform(rng, -60, 0), Uniform(rng, -60, 0),  Uniform(rng, 0, 60),
          Uniform(rng, 0, 60),  Uniform(rng, -30, 30), Uniform(rng, -30, 30),
          Uniform(rng, -30, 30)};
}

// True when every smoothed |.| argument is at least kKinkMarginDeg from zero.
bool AwayFromKinks(const std::array<double, kNumControls>& d_deg) {
  const aero::SurfaceCombinations<double> c = aero::CombineSurfaces(d_deg);
  return std::abs(c.aileron) > kKinkMarginDeg &&
         std::abs(c.differential_flap) > kKinkMarginDeg &&
         std::abs(c.rudder) > kKinkMarginDeg;
}

bool AwayFromAlphaHold(double alpha_deg) {
  return std::abs(alpha_deg - aero::tm4302::kLowAlphaHoldDeg) > kKinkMarginDeg;
}

// Probes one point; returns the worst relative error (or a large number on failure).
double ExpectGradientsMatch(const ceres::CostFunction& cost, const double* const* params,
                            int num_blocks, const RiddersSteps& steps,
                            const std::string& where) {
  const std::vector<const ceres::Manifold*> manifolds(num_blocks, nullptr);
  const ceres::GradientChecker checker(&cost, &manifolds, RiddersOptions(steps));
  ceres::GradientChecker::ProbeResults results;
  const bool ok = checker.Probe(params, kRelativePrecision, &results);
  EXPECT_TRUE(ok) << where << "\n" << results.error_log;
  return ok ? results.maximum_relative_error : 1.0;
}

struct CoefficientPoint {
  double alpha_deg, beta_deg;
  std::array<double, kNumControls> deflections_deg;
};

CoefficientPoint RandomCoefficientPoint(std::mt19937* rng, double alpha_deg) {
  CoefficientPoint p;
  p.alpha_deg = alpha_deg;
  do {
    p.beta_deg = Uniform(rng, -5, 5);
  } while (std::abs(p.beta_deg) <= kKinkMarginDeg);
  do {
    p.deflections_deg = RandomDeflectionsDeg(rng);
  } while (!AwayFromKinks(p.deflections_deg));
  return p;
}

// Alphas that sit on the table breakpoints: within 1e-3 deg (but 5e-4 deg clear, for
// the stencil, see above) of the Cn,o knots and the Table A11 knots, and just above the
// 1.84 deg hold of Tables A6 / A10.
std::vector<double> BreakpointAlphasDeg(std::mt19937* rng) {
  std::vector<double> alphas;
  for (double knot : {-5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 12.0, 14.0, 16.0}) {
    for (double side : {-1.0, 1.0})
      alphas.push_back(knot + side * Uniform(rng, 5e-4, 1e-3));
  }
  // A little above 1.84, but farther than any stencil reaches (see above).
  alphas.push_back(aero::tm4302::kLowAlphaHoldDeg + 0.1);
  alphas.push_back(aero::tm4302::kLowAlphaHoldDeg + 0.3);
  // And below it, where the A6/A10 terms are constant in alpha.
  alphas.push_back(aero::tm4302::kLowAlphaHoldDeg - 0.1);
  return alphas;
}

void CheckCoefficientGradients(bool with_rates) {
  std::mt19937 rng(with_rates ? 101 : 100);
  const CoefficientsCost cost(new BodyCoefficientsFunctor{with_rates});
  std::vector<double> alphas;
  for (int i = 0; i < 60; ++i) {
    double a;
    do {
      a = Uniform(&rng, 0, 20);
    } while (!AwayFromAlphaHold(a));
    alphas.push_back(a);
  }
  for (double a : BreakpointAlphasDeg(&rng)) alphas.push_back(a);
  double worst = 0.0;
  for (double a : alphas) {
    CoefficientPoint p = RandomCoefficientPoint(&rng, a);
    const double* params[] = {&p.alpha_deg, &p.beta_deg, p.deflections_deg.data()};
    worst = std::max(worst, ExpectGradientsMatch(cost, params, 3, kDefaultSteps,
                                                 "alpha_deg = " + std::to_string(a)));
  }
  std::cout << "BodyCoefficients (rates " << with_rates << "): worst relative error "
            << worst << " over " << alphas.size() << " points\n";
}

TEST(DynamicsDerivativesTest, BodyCoefficientsJacobianMatchesFiniteDifferences) {
  CheckCoefficientGradients(false);
}

TEST(DynamicsDerivativesTest,
     BodyCoefficientsWithDampingJacobianMatchesFiniteDifferences) {
  CheckCoefficientGradients(true);
}

struct StatePoint {
  std::array<double, kNumStates> x;
  std::array<double, kNumControls> u;  // rad
  RiddersSteps steps = kDefaultSteps;  // for the gradient check
};

// A state in the envelope with the attitude given by alpha, beta, sigma (deg), the
// quaternion scaled off unit norm within the path-constraint band.
StatePoint MakeStatePoint(std::mt19937* rng, double alpha_deg, double beta_deg,
                          double sigma_deg) {
  StatePoint p;
  auto& x = p.x;
  x[kH] = Uniform(rng, 0, 10000);
  x[kPhi] = Uniform(rng, 15, 25) * kDeg;
  x[kLambda] = Uniform(rng, 15, 25) * kDeg;
  x[kV] = Uniform(rng, 90, 250);
  x[kGamma] = Uniform(rng, -30, 0) * kDeg;
  x[kPsi] = Uniform(rng, 0, 180) * kDeg;
  for (int i = kWx; i <= kWz; ++i) x[i] = Uniform(rng, -5, 5) * kDeg;
  QuaternionFromAngles(x[kGamma], x[kPsi], alpha_deg * kDeg, beta_deg * kDeg,
                       sigma_deg * kDeg, &x[kE1]);
  const double scale = Uniform(rng, 0.98, 1.02);
  for (int i = kE1; i <= kE4; ++i) x[i] *= scale;
  std::array<double, kNumControls> d_deg;
  do {
    d_deg = RandomDeflectionsDeg(rng);
  } while (!AwayFromKinks(d_deg));
  for (int i = 0; i < kNumControls; ++i) p.u[i] = d_deg[i] * kDeg;
  return p;
}

// Sets gamma and psi and rebuilds the quaternion for the given aerodynamic angles (deg),
// since the attitude that gives alpha, beta, sigma depends on the flight path.
void SetFlightPath(double gamma, double psi, double alpha_deg, double beta_deg,
                   double sigma_deg, StatePoint* p) {
  p->x[kGamma] = gamma;
  p->x[kPsi] = psi;
  QuaternionFromAngles(gamma, psi, alpha_deg * kDeg, beta_deg * kDeg, sigma_deg * kDeg,
                       &p->x[kE1]);
}

double RandomBetaDeg(std::mt19937* rng) {
  double b;
  do {
    b = Uniform(rng, -5, 5);
  } while (std::abs(b) <= kKinkMarginDeg);
  return b;
}

void CheckStateRateGradients(bool rate_damping) {
  std::mt19937 rng(rate_damping ? 201 : 200);
  Vehicle vehicle;
  vehicle.rate_damping = rate_damping;
  std::vector<StatePoint> points;
  for (int i = 0; i < 60; ++i) {
    double a;
    do {
      a = Uniform(&rng, 0, 20);
    } while (!AwayFromAlphaHold(a));
    points.push_back(
        MakeStatePoint(&rng, a, RandomBetaDeg(&rng), Uniform(&rng, -40, 40)));
  }
  for (double a : BreakpointAlphasDeg(&rng)) {
    points.push_back(
        MakeStatePoint(&rng, a, RandomBetaDeg(&rng), Uniform(&rng, -40, 40)));
    // Only the A11 edge is a kink the default stencil could reach (see above).
    if (rate_damping && std::abs(a) < 1e-2) points.back().steps = kFineSteps;
  }
  double worst = 0.0;
  for (const StatePoint& p : points) {
    // The point must really be where it was built (alpha, beta from the quaternion).
    const AerodynamicAngles<double> angles =
        AnglesFromStates(p.x[kGamma], p.x[kPsi], &p.x[kE1]);
    ASSERT_GT(std::abs(angles.beta) / kDeg, kKinkMarginDeg);
    StateRatesFunctor functor{vehicle};
    const double r = p.steps.relative_step;
    functor.x_shift[kH] = kEarthRadius;
    for (int i = kWx; i <= kWz; ++i) functor.x_shift[i] = 1e-3 / r;
    if (r < kDefaultSteps.relative_step) {
      // Steps as with the default r at this point's magnitudes (|phi|, |u| < 1).
      functor.x_shift[kPhi] = functor.x_shift[kLambda] = kDefaultSteps.relative_step / r;
      functor.x_shift[kV] = p.x[kV] * (kDefaultSteps.relative_step / r);
      functor.u_shift.fill(kDefaultSteps.relative_step / r);
    }
    const StateRatesCost cost(new StateRatesFunctor(functor));
    std::array<double, kNumStates> xs = p.x;
    std::array<double, kNumControls> us = p.u;
    for (int i = 0; i < kNumStates; ++i) xs[i] += functor.x_shift[i];
    for (int i = 0; i < kNumControls; ++i) us[i] += functor.u_shift[i];
    const double* params[] = {xs.data(), us.data()};
    worst = std::max(worst, ExpectGradientsMatch(
                                cost, params, 2, p.steps,
                                "alpha_deg = " + std::to_string(angles.alpha / kDeg)));
  }
  std::cout << "StateRates (rate damping " << rate_damping << "): worst relative error "
            << worst << " over " << points.size() << " points\n";
}

TEST(DynamicsDerivativesTest, StateRatesJacobianMatchesFiniteDifferences) {
  CheckStateRateGradients(false);
}

TEST(DynamicsDerivativesTest, StateRatesWithDampingJacobianMatchesFiniteDifferences) {
  CheckStateRateGradients(true);
}

// Table A11 terms must damp: d(dw_i/dt)/dw_i = qS l^2 C_i / (2 V I_i) < 0, and they must
// be absent when the option is off.
TEST(DynamicsDerivativesTest, RateDampingEntersOnlyWhenEnabledAndDamps) {
  std::mt19937 rng(300);
  StatePoint p = MakeStatePoint(&rng, 8.0, 2.0, 10.0);
  for (bool damping : {false, true}) {
    Vehicle vehicle;
    vehicle.rate_damping = damping;
    const StateRatesCost cost(new StateRatesFunctor{vehicle});
    std::array<double, kNumStates> xdot;
    Eigen::Matrix<double, kNumStates, kNumStates, Eigen::RowMajor> jx;
    Eigen::Matrix<double, kNumStates, kNumControls, Eigen::RowMajor> ju;
    const double* params[] = {p.x.data(), p.u.data()};
    double* jacobians[] = {jx.data(), ju.data()};
    ASSERT_TRUE(cost.Evaluate(params, xdot.data(), jacobians));

    const FlightCondition<double> fc =
        EvaluateFlightCondition(vehicle, p.x.data(), p.u.data());
    const aero::DampingDerivatives<double> k =
        aero::DampingDerivativesAt(fc.alpha / kDeg);
    const double qs = fc.dynamic_pressure * vehicle.reference_area;
    const double b = vehicle.reference_span, c = vehicle.reference_chord, v = p.x[kV];
    // The gyroscopic term of each Euler equation holds the other two rates only, so the
    // diagonal is pure aerodynamic damping.
    const double damp_x = damping ? qs * b * b * k.clp / (2 * v * vehicle.ixx) : 0.0;
    const double damp_y = damping ? qs * c * c * k.cmq / (2 * v * vehicle.iyy) : 0.0;
    const double damp_z = damping ? qs * b * b * k.cnr / (2 * v * vehicle.izz) : 0.0;
    EXPECT_NEAR(jx(kWx, kWx), damp_x, 1e-12 * std::abs(damp_x));
    EXPECT_NEAR(jx(kWy, kWy), damp_y, 1e-12 * std::abs(damp_y));
    EXPECT_NEAR(jx(kWz, kWz), damp_z, 1e-12 * std::abs(damp_z));
    // Off the diagonal only the gyroscopic terms (and, with damping, the cross
    // derivatives Clr, Cnp) appear.
    const double cross_xz = damping ? qs * b * b * k.clr / (2 * v * vehicle.ixx) : 0.0;
    const double cross_zx = damping ? qs * b * b * k.cnp / (2 * v * vehicle.izz) : 0.0;
    EXPECT_NEAR(jx(kWx, kWz),
                -(vehicle.izz - vehicle.iyy) * p.x[kWy] / vehicle.ixx + cross_xz, 1e-12);
    EXPECT_NEAR(jx(kWz, kWx),
                -(vehicle.iyy - vehicle.ixx) * p.x[kWy] / vehicle.izz + cross_zx, 1e-12);
    EXPECT_NEAR(jx(kWy, kWx), -(vehicle.ixx - vehicle.izz) * p.x[kWz] / vehicle.iyy,
                1e-12);
    if (damping) {
      EXPECT_LT(damp_x, 0.0);
      EXPECT_LT(damp_y, 0.0);
      EXPECT_LT(damp_z, 0.0);
    }
    // Rates never enter the forces, so the translational rows ignore them.
    for (int row = 0; row < kNumTranslationalStates; ++row) {
      for (int col = kWx; col <= kWz; ++col) EXPECT_EQ(jx(row, col), 0.0);
    }
  }
}

// ---------------------------------------------------------------------------------------
// b. Rigid-body physics with the aerodynamics off.

using RotState = std::array<double, kNumRotationalStates>;  // wx, wy, wz, e1..e4

void TorqueFreeRates(const RotState& s, RotState* sdot) {
  static const Vehicle vehicle;
  const FlightCondition<double> fc{};  // all moments zero
  std::array<double, kNumStates> x{};
  for (int i = 0; i < kNumRotationalStates; ++i) x[kWx + i] = s[i];
  RotationalRates(vehicle, x.data(), fc, sdot->data());
}

double KineticEnergy(const Vehicle& v, const RotState& s) {
  return 0.5 * (v.ixx * s[0] * s[0] + v.iyy * s[1] * s[1] + v.izz * s[2] * s[2]);
}

Eigen::Vector3d BodyMomentum(const Vehicle& v, const RotState& s) {
  return {v.ixx * s[0], v.iyy * s[1], v.izz * s[2]};
}

double QuaternionNorm(const RotState& s) {
  return std::sqrt(s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6]);
}

TEST(DynamicsPhysicsTest, PrincipalAxisSpinKeepsRatesConstant) {
  const Vehicle vehicle;
  const FlightCondition<double> fc{};
  std::mt19937 rng(400);
  for (int axis = 0; axis < 3; ++axis) {
    for (double w : {0.3, -1.2, 1e-3}) {
      std::array<double, kNumStates> x{};
      x[kWx + axis] = w;
      std::array<double, 4> e;
      QuaternionFromAngles(Uniform(&rng, -0.5, 0), Uniform(&rng, 0, 3), 0.1, 0.02, 0.3,
                           e.data());
      for (int i = 0; i < 4; ++i) x[kE1 + i] = e[i];
      std::array<double, kNumRotationalStates> xdot;
      RotationalRates(vehicle, x.data(), fc, xdot.data());
      EXPECT_EQ(xdot[0], 0.0);
      EXPECT_EQ(xdot[1], 0.0);
      EXPECT_EQ(xdot[2], 0.0);
    }
  }
}

TEST(DynamicsPhysicsTest, QuaternionNormRateIsZero) {
  const Vehicle vehicle;
  const FlightCondition<double> fc{};
  std::mt19937 rng(401);
  for (int trial = 0; trial < 1000; ++trial) {
    std::array<double, kNumStates> x{};
    for (int i = kWx; i <= kWz; ++i) x[i] = Uniform(&rng, -1, 1);
    for (int i = kE1; i <= kE4; ++i) x[i] = Uniform(&rng, -0.6, 0.6);
    std::array<double, kNumRotationalStates> xdot;
    RotationalRates(vehicle, x.data(), fc, xdot.data());
    double dot = 0.0;
    for (int i = 0; i < 4; ++i) dot += x[kE1 + i] * xdot[3 + i];
    ASSERT_LT(std::abs(2.0 * dot), 1e-15);
  }
}

// Eq. (8) must be the kinematics of the attitude matrix's convention: with omega the
// body rate, dA/dt = -[omega x] A (model.md section 3). A sign or ordering slip in
// [omega] would still conserve |e| but fail this.
TEST(DynamicsPhysicsTest, QuaternionRateMatchesAttitudeMatrixKinematics) {
  const Vehicle vehicle;
  const FlightCondition<double> fc{};
  std::mt19937 rng(402);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<double, kNumStates> x{};
    for (int i = kWx; i <= kWz; ++i) x[i] = Uniform(&rng, -0.5, 0.5);
    Eigen::Vector4d e;
    for (int i = 0; i < 4; ++i) e(i) = Uniform(&rng, -1, 1);
    e *= Uniform(&rng, 0.98, 1.02) / e.norm();
    for (int i = 0; i < 4; ++i) x[kE1 + i] = e(i);
    std::array<double, kNumRotationalStates> xdot;
    RotationalRates(vehicle, x.data(), fc, xdot.data());
    const Eigen::Vector4d edot(xdot[3], xdot[4], xdot[5], xdot[6]);
    const double dt = 1e-5;
    const Eigen::Vector4d ep = e + dt * edot, em = e - dt * edot;
    const Mat3<double> a_dot =
        (AttitudeMatrix(ep.data()) - AttitudeMatrix(em.data())) / (2 * dt);
    Mat3<double> w_cross;
    w_cross << 0, -x[kWz], x[kWy], x[kWz], 0, -x[kWx], -x[kWy], x[kWx], 0;
    const Mat3<double> expected = -w_cross * AttitudeMatrix(e.data());
    ASSERT_LT((a_dot - expected).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(DynamicsPhysicsTest, TorqueFreeMotionConservesInvariants) {
  namespace odeint = boost::numeric::odeint;
  const Vehicle vehicle;
  // A general tumble: all three rates, mostly about the intermediate axis (y), which is
  // unstable, so the rates change a lot over 100 s. Quaternion off unit norm on purpose.
  RotState s0 = {0.05, 0.4, -0.1, 0, 0, 0, 0};
  {
    std::array<double, 4> e;
    QuaternionFromAngles(-0.2, 1.0, 0.15, 0.03, 0.4, e.data());
    for (int i = 0; i < 4; ++i) s0[3 + i] = 1.01 * e[i];
  }
  const double t0 = KineticEnergy(vehicle, s0);
  const Eigen::Vector3d h0_body = BodyMomentum(vehicle, s0);
  const Eigen::Vector3d h0_ned =
      AttitudeMatrix(&s0[3]).transpose() * h0_body;  // inertial (NED here) momentum
  const double n0 = QuaternionNorm(s0);

  RotState s = s0;
  double max_rate_change = 0.0;
  auto observer = [&](const RotState& state, double) {
    max_rate_change = std::max(max_rate_change, std::abs(state[1] - s0[1]));
  };
  odeint::integrate_adaptive(
      odeint::make_controlled(1e-12, 1e-12, odeint::runge_kutta_fehlberg78<RotState>()),
      [](const RotState& state, RotState& dstate, double) {
        TorqueFreeRates(state, &dstate);
      },
      s, 0.0, 100.0, 0.01, observer);

  // The motion really is non-trivial (the y spin has flipped or wandered far).
  EXPECT_GT(max_rate_change, 0.1);
  EXPECT_NEAR(KineticEnergy(vehicle, s) / t0, 1.0, 1e-9);
  EXPECT_NEAR(BodyMomentum(vehicle, s).norm() / h0_body.norm(), 1.0, 1e-9);
  EXPECT_NEAR(QuaternionNorm(s) / n0, 1.0, 1e-9);
  // Torque-free, the momentum vector is fixed in the (here inertial) NED frame: this ties
  // eq. (7)'s body rates to eq. (8)'s attitude convention.
  const Eigen::Vector3d h_ned =
      AttitudeMatrix(&s[3]).transpose() * BodyMomentum(vehicle, s);
  EXPECT_LT((h_ned - h0_ned).norm() / h0_ned.norm(), 1e-9);
}

// ---------------------------------------------------------------------------------------
// c. Kinematic rows and a symmetric-flight check with the aerodynamics on.

TEST(DynamicsTranslationTest, KinematicRowsAreEquationsOneToThree) {
  std::mt19937 rng(500);
  for (bool damping : {false, true}) {
    Vehicle vehicle;
    vehicle.rate_damping = damping;
    for (int trial = 0; trial < 200; ++trial) {
      const StatePoint p = MakeStatePoint(&rng, Uniform(&rng, 0, 20),
                                          Uniform(&rng, -5, 5), Uniform(&rng, -40, 40));
      const auto& x = p.x;
      std::array<double, kNumStates> xdot;
      StateRates(vehicle, x.data(), p.u.data(), xdot.data());
      const double r = kEarthRadius + x[kH];
      const double v = x[kV], g = x[kGamma], psi = x[kPsi];
      EXPECT_DOUBLE_EQ(xdot[kH], v * std::sin(g));
      EXPECT_DOUBLE_EQ(xdot[kPhi], v * std::cos(g) * std::cos(psi) / r);
      EXPECT_DOUBLE_EQ(xdot[kLambda],
                       v * std::cos(g) * std::sin(psi) / (r * std::cos(x[kPhi])));
    }
  }
}

// At beta = 0 the spec's lift and drag are the body force projected on the stability
// axes: D = -F . v_hat, L = -F . z_s with z_s = (-sin a, 0, cos a); and the moments and
// qbar are as section 2 states.
TEST(DynamicsTranslationTest, ForcesAndMomentsFollowSpec) {
  std::mt19937 rng(501);
  const Vehicle vehicle;
  for (int trial = 0; trial < 100; ++trial) {
    const StatePoint p =
        MakeStatePoint(&rng, Uniform(&rng, 0, 20), 0.0, Uniform(&rng, -40, 40));
    const FlightCondition<double> fc =
        EvaluateFlightCondition(vehicle, p.x.data(), p.u.data());
    const double rho = aero::Ussa76Density(p.x[kH]);
    EXPECT_NEAR(fc.dynamic_pressure, 0.5 * rho * p.x[kV] * p.x[kV],
                1e-12 * fc.dynamic_pressure);
    const double qs = fc.dynamic_pressure * vehicle.reference_area;
    const aero::AeroCoefficients<double>& c = fc.coefficients;
    const Eigen::Vector3d force = qs * Eigen::Vector3d(c.cx, c.cy, c.cz);
    const double a = fc.alpha;
    ASSERT_NEAR(fc.beta, 0.0, 1e-12);
    const Eigen::Vector3d v_hat(std::cos(a), 0.0, std::sin(a));
    const Eigen::Vector3d z_stab(-std::sin(a), 0.0, std::cos(a));
    const double scale = 1e-12 * force.norm();
    EXPECT_NEAR(fc.drag, -force.dot(v_hat), scale);
    EXPECT_NEAR(fc.lift, -force.dot(z_stab), scale);
    EXPECT_NEAR(fc.side, force(1), scale);
    EXPECT_NEAR(fc.moment[0], qs * vehicle.reference_span * c.cl, 1e-12 * std::abs(qs));
    EXPECT_NEAR(fc.moment[1], qs * vehicle.reference_chord * c.cm, 1e-12 * std::abs(qs));
    EXPECT_NEAR(fc.moment[2], qs * vehicle.reference_span * c.cn, 1e-12 * std::abs(qs));
    // The coefficients are TM-4302's at this alpha, beta and deflections (deg).
    std::array<double, kNumControls> d_deg;
    for (int i = 0; i < kNumControls; ++i) d_deg[i] = p.u[i] / kDeg;
    const aero::AeroCoefficients<double> direct =
        aero::BodyCoefficients(fc.alpha / kDeg, fc.beta / kDeg, d_deg);
    EXPECT_NEAR(c.cx, direct.cx, 1e-12);
    EXPECT_NEAR(c.cy, direct.cy, 1e-12);
    EXPECT_NEAR(c.cz, direct.cz, 1e-12);
    EXPECT_NEAR(c.cl, direct.cl, 1e-12);
    EXPECT_NEAR(c.cm, direct.cm, 1e-12);
    EXPECT_NEAR(c.cn, direct.cn, 1e-12);
  }
}

// Independent of how eqs. (4)-(6) split the force into D, L, Y: their aerodynamic parts
// must be the body force qS (CX, CY, CZ), rotated to NED with A^T, projected on the
// velocity and on the directions in which gamma and psi turn it. This ties the bank and
// sideslip conventions of section 3 to the force terms, at general beta and sigma.
TEST(DynamicsTranslationTest, AerodynamicTermsAreProjectionsOfBodyForce) {
  std::mt19937 rng(504);
  const Vehicle vehicle;
  for (int trial = 0; trial < 200; ++trial) {
    const StatePoint p = MakeStatePoint(&rng, Uniform(&rng, 0, 20), Uniform(&rng, -5, 5),
                                        Uniform(&rng, -40, 40));
    const FlightCondition<double> fc =
        EvaluateFlightCondition(vehicle, p.x.data(), p.u.data());
    FlightCondition<double> no_forces = fc;
    no_forces.drag = no_forces.lift = no_forces.side = 0.0;
    std::array<double, kNumTranslationalStates> with, without;
    TranslationalRates(vehicle, p.x.data(), fc, with.data());
    TranslationalRates(vehicle, p.x.data(), no_forces, without.data());

    const double qs = fc.dynamic_pressure * vehicle.reference_area;
    const aero::AeroCoefficients<double>& c = fc.coefficients;
    const Eigen::Vector3d force_ned =
        AttitudeMatrix(&p.x[kE1]).transpose() * (qs * Eigen::Vector3d(c.cx, c.cy, c.cz));
    const double g = p.x[kGamma], psi = p.x[kPsi], v = p.x[kV], m = vehicle.mass;
    const Eigen::Vector3d along(std::cos(g) * std::cos(psi), std::cos(g) * std::sin(psi),
                                -std::sin(g));
    const Eigen::Vector3d d_along_d_gamma(-std::sin(g) * std::cos(psi),
                                          -std::sin(g) * std::sin(psi), -std::cos(g));
    const Eigen::Vector3d d_along_d_psi_unit(-std::sin(psi), std::cos(psi), 0.0);
    const double accel_scale = force_ned.norm() / m;
    EXPECT_NEAR(with[kV] - without[kV], force_ned.dot(along) / m, 1e-12 * accel_scale);
    EXPECT_NEAR(with[kGamma] - without[kGamma], force_ned.dot(d_along_d_gamma) / (m * v),
                1e-12 * accel_scale / v);
    EXPECT_NEAR(with[kPsi] - without[kPsi],
                force_ned.dot(d_along_d_psi_unit) / (m * v * std::cos(g)),
                1e-12 * accel_scale / (v * std::cos(g)));
    // Forces do not enter the kinematic rows.
    for (int i : {kH, kPhi, kLambda}) EXPECT_EQ(with[i], without[i]);
  }
}

// Wings level, no sideslip, symmetric surfaces, on the equator: the aerodynamic part of
// eq. (6) vanishes and only the Coriolis term -2 W cos(phi) cos(psi) tan(gamma) is left.
TEST(DynamicsTranslationTest, SymmetricWingsLevelFlightDoesNotTurn) {
  std::mt19937 rng(502);
  const Vehicle vehicle;
  for (int trial = 0; trial < 100; ++trial) {
    StatePoint p = MakeStatePoint(&rng, Uniform(&rng, 0, 20), 0.0, 0.0);
    p.x[kPhi] = 0.0;
    const double upper = Uniform(&rng, -60, 0) * kDeg;
    const double lower = Uniform(&rng, 0, 60) * kDeg;
    const double wing = Uniform(&rng, -30, 30) * kDeg;
    p.u = {upper, upper, lower, lower, wing, wing, 0.0};
    std::array<double, kNumStates> xdot;
    StateRates(vehicle, p.x.data(), p.u.data(), xdot.data());
    const double coriolis =
        -2.0 * kEarthRate * std::cos(p.x[kPsi]) * std::tan(p.x[kGamma]);
    EXPECT_LT(std::abs(xdot[kPsi]), 1e-3);
    EXPECT_NEAR(xdot[kPsi], coriolis, 1e-12);
    // No side force either.
    const FlightCondition<double> fc =
        EvaluateFlightCondition(vehicle, p.x.data(), p.u.data());
    EXPECT_NEAR(fc.side, 0.0, 1e-9 * std::abs(fc.lift));
  }
}

// Positive bank turns toward increasing psi (model.md section 3, eq. 6).
TEST(DynamicsTranslationTest, PositiveBankTurnsRight) {
  std::mt19937 rng(503);
  const Vehicle vehicle;
  for (double sigma_deg : {10.0, 30.0, -30.0}) {
    StatePoint p = MakeStatePoint(&rng, 10.0, 0.0, sigma_deg);
    p.x[kPhi] = 0.0;
    SetFlightPath(0.0, p.x[kPsi], 10.0, 0.0, sigma_deg, &p);
    p.u = {-0.2, -0.2, 0.2, 0.2, 0.0, 0.0, 0.0};
    std::array<double, kNumStates> xdot;
    StateRates(vehicle, p.x.data(), p.u.data(), xdot.data());
    const FlightCondition<double> fc =
        EvaluateFlightCondition(vehicle, p.x.data(), p.u.data());
    EXPECT_NEAR(xdot[kPsi],
                fc.lift * std::sin(sigma_deg * kDeg) / (vehicle.mass * p.x[kV]),
                1e-9 * std::abs(xdot[kPsi]));
    ASSERT_GT(fc.lift, 0.0);  // alpha = 10 deg, nearly clean: the vehicle lifts
    EXPECT_EQ(xdot[kPsi] > 0, sigma_deg > 0);
  }
}

// The rates on 20-wide Jets (the time-invariant problem's local Jets) against 24-wide
// ones: each derivative direction is its own computation, so the same bits, at random
// points and on the kinks (beta = 0, zero deflections).
TEST(DynamicsDerivativesTest, StateRatesOnTwentyAndTwentyFourWideJetsAgreeBitForBit) {
  std::mt19937 rng(202);
  const Vehicle vehicle;
  for (int i = 0; i < 200; ++i) {
    StatePoint p =
        MakeStatePoint(&rng, Uniform(&rng, 0, 20),
                       i % 4 == 0 ? 0.0 : Uniform(&rng, -5, 5), Uniform(&rng, -40, 40));
    if (i % 3 == 0) p.u.fill(0.0);
    using J20 = ceres::Jet<double, 20>;
    using J24 = ceres::Jet<double, 24>;
    J20 x20[kNumStates], u20[kNumControls], f20[kNumStates];
    J24 x24[kNumStates], u24[kNumControls], f24[kNumStates];
    for (int k = 0; k < kNumStates; ++k) {
      x20[k] = J20(p.x[k], k);
      x24[k] = J24(p.x[k], k);
    }
    for (int k = 0; k < kNumControls; ++k) {
      u20[k] = J20(p.u[k], kNumStates + k);
      u24[k] = J24(p.u[k], kNumStates + k);
    }
    StateRates(vehicle, x20, u20, f20);
    StateRates(vehicle, x24, u24, f24);
    for (int r = 0; r < kNumStates; ++r) {
      ASSERT_EQ(std::memcmp(&f20[r].a, &f24[r].a, sizeof(double)), 0) << i << " " << r;
      for (int k = 0; k < 20; ++k)
        ASSERT_EQ(std::memcmp(&f20[r].v[k], &f24[r].v[k], sizeof(double)), 0)
            << "point " << i << " rate " << r << " direction " << k << ": " << f20[r].v[k]
            << " vs " << f24[r].v[k];
    }
  }
}

}  // namespace
}  // namespace ttc::hl20
