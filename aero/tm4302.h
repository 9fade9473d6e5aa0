// NASA TM-4302 preliminary subsonic aerodynamic model of the HL-20 (Jackson & Cruz,
// 1992), as pinned down in model.md section 4.
//
// Inputs in degrees (alpha, beta, deflections), coefficients per degree where the TM
// says so, outputs in body axes: CX (forward), CY (right), CZ (down), Cl, Cm, Cn.
// Build-up, TM-4302 eqs. (1)-(6), landing gear and ground effect off:
//   CX = CX,o(a,b) + CXde de + CX|da| |da| + CXdf+ df+ + CXdf- df- + CX|ddf| |ddf| +
//   CX|dr| |dr| CY = CYb b + CYda da + CYddf ddf + CYdr dr CZ = CZ,o(a,b) + CZde de +
//   CZdf+ df+ + CZdf- df- Cl = Clb b + Clda da + Clddf ddf + Cldr dr + Clp pb/2V + Clr
//   rb/2V Cm = Cm,o(a,b) + Cmde de + Cm|da| |da| + Cmdf+ df+ + Cmdf- df- + Cmq qc/2V Cn =
//   Cn,o(a,b) + Cnda da + Cnddf ddf + Cndr dr + Cnp pb/2V + Cnr rb/2V
// The polynomial fits (eqs. 13-28) are in the N, A, Y measurement axes; CX = -CA and
// CZ = -CN, except CX|ddf|, which follows Table A9's sign (model.md section 4).
#ifndef TTC_AERO_TM4302_H_
#define TTC_AERO_TM4302_H_

#include <array>
#include <cmath>
#include <tuple>

#include "aero/natural_cubic_spline.h"
#include "aero/scalar.h"

namespace ttc::aero {

// Order of the seven physical surfaces everywhere in the program (model.md section 2).
enum Surface { kBfUl = 0, kBfUr, kBfLl, kBfLr, kWfL, kWfR, kRudder, kNumSurfaces };

// TM-4302 Figure 4: linear combinations of the physical surfaces, degrees.
template <typename T>
struct SurfaceCombinations {
  T aileron;            // da  = (wfl - wfr) / 2
  T elevator;           // de  = (wfl + wfr) / 2
  T positive_flap;      // df+ = (bfll + bflr) / 2
  T negative_flap;      // df- = (bful + bfur) / 2
  T differential_flap;  // ddf = (bful + bfll - bfur - bflr) / 2
  T rudder;             // dr
};

template <typename T>
SurfaceCombinations<T> CombineSurfaces(const std::array<T, kNumSurfaces>& d) {
  SurfaceCombinations<T> c;
  c.aileron = 0.5 * (d[kWfL] - d[kWfR]);
  c.elevator = 0.5 * (d[kWfL] + d[kWfR]);
  c.positive_flap = 0.5 * (d[kBfLl] + d[kBfLr]);
  c.negative_flap = 0.5 * (d[kBfUl] + d[kBfUr]);
  c.differential_flap = 0.5 * (d[kBfUl] + d[kBfLl] - d[kBfUr] - d[kBfLr]);
  c.rudder = d[kRudder];
  return c;
}

// Body-axis coefficient set.
template <typename T>
struct AeroCoefficients {
  T cx, cy, cz, cl, cm, cn;
};

// Optional rate damping (Table A11). Rates in rad/s, speed in m/s, lengths in m.
template <typename T>
struct BodyRates {
  T p, q, r;
  T airspeed;
  double span;
  double chord;
};

namespace tm4302 {

// Reference values, TM-4302 Table IV (ft, ft^2), converted with 1 ft = 0.3048 m.
constexpr double kFoot = 0.3048;
constexpr double kReferenceArea = 286.45 * kFoot * kFoot;  // m^2
constexpr double kReferenceChord = 28.24 * kFoot;          // m, pitch
constexpr double kReferenceSpan = 13.89 * kFoot;           // m, roll and yaw

// Eqs. (15), (16), per degree of sideslip.
constexpr double kCYbeta = -0.01242;
constexpr double kClbeta = -0.00787;

// Differential wing flaps and rudder fits are constant below this alpha (Tables A6, A10).
constexpr double kLowAlphaHoldDeg = 1.84;

// Table breakpoints clamp the model's inputs (model.md section 4).
constexpr double kAlphaMinDeg = -10.0, kAlphaMaxDeg = 30.0;
constexpr double kBetaMinDeg = -10.0, kBetaMaxDeg = 10.0;

// Eq. (14): columns CN,o  Cm,o  CA,o; rows the basis of eq. (13)
// [1, a, a^2, a^3, a^4, a^5, a^6, |b|, b^2, |b|^3, b^4, a|b|].
constexpr double kBasic[12][3] = {
    {-9.025e-2, 2.632e-2, 7.362e-2},    {4.070e-2, -2.226e-3, -2.560e-4},
    {3.094e-5, -1.859e-5, -2.208e-4},   {1.564e-5, 6.001e-7, -2.262e-6},
    {-1.386e-6, 1.828e-7, 2.966e-7},    {2.545e-8, -9.733e-9, -3.640e-9},
    {-1.189e-10, 1.710e-10, 9.388e-12}, {2.564e-3, -5.233e-4, -5.299e-4},
    {8.501e-4, 6.795e-5, -4.709e-4},    {-1.156e-4, -1.993e-5, 8.572e-5},
    {3.416e-6, 1.341e-6, -4.199e-6},    {-4.862e-4, 6.061e-5, 1.295e-4}};

// Eq. (18), symmetric wing flaps: CNde  Cmde  CAde on [1, a, a^2, a^3, a^4].
constexpr double kElevator[5][3] = {{5.140e-3, -1.903e-3, -1.854e-4},
                                    {3.683e-5, -1.593e-5, 2.830e-6},
                                    {-6.092e-6, 2.611e-6, -6.966e-7},
                                    {2.818e-9, 5.116e-8, 1.323e-7},
                                    {-2.459e-9, -1.626e-9, -2.758e-9}};

// Eq. (20), differential wing flaps: CN|da|  Cm|da|  CA|da|  CYda  Cnda  Clda.
// CN|da| is set to zero in the model (TM text) and is not used.
constexpr double kAileron[5][6] = {
    {-2.503e-4, 1.471e-4, 9.776e-4, 3.357e-3, -2.769e-3, 2.538e-3},
    {4.987e-5, 4.673e-5, -2.703e-5, -1.661e-5, -4.377e-5, 1.963e-5},
    {-2.274e-6, -8.282e-6, -8.303e-6, -3.280e-6, 9.952e-6, -3.725e-6},
    {-1.407e-7, 4.891e-7, 6.645e-7, 5.526e-8, -3.642e-7, 3.539e-8},
    {5.135e-9, -8.742e-9, -1.273e-8, -3.269e-10, 4.692e-9, -1.778e-10}};

// Eq. (22), positive (lower) body flaps: CNdf+  Cmdf+  CAdf+ on [1, a^2, a^4].
constexpr double kPositiveFlap[3][3] = {{3.779e-3, -9.896e-4, 1.310e-4},
                                        {-7.017e-7, -1.494e-9, 1.565e-6},
                                        {1.400e-10, 6.303e-11, -1.542e-9}};

// Eq. (24), negative (upper) body flaps: CNdf-  Cmdf-  CAdf- on [1, a, a^2, a^3, a^4].
constexpr double kNegativeFlap[5][3] = {{3.711e-3, -1.086e-3, -4.415e-4},
                                        {-3.547e-5, 1.570e-5, -4.056e-6},
                                        {-2.706e-6, 4.174e-7, -4.657e-7},
                                        {2.938e-7, -1.133e-7, 0.0},
                                        {-5.552e-9, 2.723e-9, 0.0}};

// Eq. (26), differential body flaps: CA|ddf|  CYddf  Cnddf  Clddf.
constexpr double kDifferentialFlap[5][4] = {{-6.043e-4, 2.672e-5, -5.107e-5, 7.453e-4},
                                            {-1.858e-5, -3.849e-5, 1.108e-5, -1.811e-5},
                                            {8.000e-7, 4.564e-7, -1.547e-8, -1.264e-7},
                                            {-4.845e-8, 1.798e-8, -1.552e-8, 9.972e-8},
                                            {1.360e-9, -4.099e-10, 1.413e-10, -2.684e-9}};

// Eq. (28), rudder: CN|dr|  Cm|dr|  CA|dr|  CYdr  Cndr  Cldr. CN|dr| and Cm|dr| are set
// to zero in the model (TM text) and are not used.
constexpr double kRudderFit[5][6] = {
    {5.173e-4, -5.116e-5, 5.812e-4, 1.855e-3, -1.278e-3, 2.260e-4},
    {7.359e-5, -1.516e-5, 1.410e-5, 1.128e-5, 1.320e-5, -1.299e-5},
    {-8.270e-7, 1.729e-6, -2.585e-6, 6.069e-6, -4.720e-6, 5.565e-6},
    {-6.034e-7, -2.481e-8, 3.051e-7, -1.780e-7, 2.371e-7, -3.382e-7},
    {2.016e-8, -7.867e-10, -8.161e-9, -1.886e-12, -3.340e-9, 6.461e-9}};

// Table A4, Cn,o on alpha x beta breakpoints (the TM prints beta >= 0 mirrored as an odd
// function; both halves are stored so that the spline sees the odd data directly).
constexpr std::array<double, 9> kCnAlphaDeg = {-10, -5, 0, 5, 10, 15, 20, 25, 30};
constexpr std::array<double, 7> kCnBetaDeg = {-10, -5, -2, 0, 2, 5, 10};
// Values at beta = 2, 5, 10 deg, per alpha row; beta < 0 is the negative mirror.
constexpr double kCnPositiveBeta[9][3] = {
    {0.46e-2, 1.15e-2, 2.30e-2},  {0.56e-2, 1.40e-2, 2.80e-2},
    {1.00e-2, 2.00e-2, 4.00e-2},  {0.50e-2, 1.40e-2, 3.00e-2},
    {0.80e-2, 1.80e-2, 3.00e-2},  {0.60e-2, 1.50e-2, 3.00e-2},
    {0.70e-2, 1.00e-2, 1.20e-2},  {0.17e-2, 0.53e-2, 0.99e-2},
    {-0.29e-2, -0.24e-2, 0.02e-2}};

// Table A11, dynamic derivatives per rad of nondimensional rate.
constexpr std::array<double, 11> kDampingAlphaDeg = {0,  5,  10, 12, 14, 16,
                                                     18, 20, 22, 25, 30};
constexpr std::array<double, 11> kCmq = {-2.03e-1, -1.58e-1, -1.16e-1, -1.76e-1,
                                         -1.76e-1, -1.75e-1, -1.74e-1, -2.52e-1,
                                         -2.99e-1, -5.71e-1, -8.00e-1};
constexpr std::array<double, 11> kCnp = {3.81e-1, 3.53e-1, 2.19e-1, 2.44e-1,
                                         1.79e-1, 1.67e-1, 2.01e-1, 2.22e-1,
                                         3.07e-1, 3.79e-1, 8.50e-1};
constexpr std::array<double, 11> kClp = {-4.98e-1, -6.00e-1, -3.98e-1, -5.79e-1,
                                         -4.25e-1, -4.99e-1, -6.49e-1, -6.19e-1,
                                         -8.10e-1, -8.72e-1, -24.10e-1};
constexpr std::array<double, 11> kCnr = {-7.94e-1,  -8.37e-1,  -9.21e-1, -9.22e-1,
                                         -8.67e-1,  -9.22e-1,  -9.46e-1, -10.07e-1,
                                         -10.90e-1, -12.86e-1, -20.41e-1};
constexpr std::array<double, 11> kClr = {4.96e-1, 5.98e-1,  8.40e-1, 8.06e-1,
                                         6.86e-1, 5.72e-1,  6.03e-1, 8.99e-1,
                                         9.57e-1, 13.57e-1, 44.90e-1};

// |d| of eq. (13)-(28), evaluated exactly: the value is std::abs, so any independent
// implementation of TM-4302 reproduces every residual to rounding. Only the derivative
// is smoothed, to d / sqrt(d^2 + eps^2) with eps = 1e-5 deg, so that the Jacobian Ceres
// sees is continuous at d = 0 (a smoothed generalized gradient of the kink; it steers
// the iterations, never the residual values). For |d| >= 1e-3 deg it differs from
// sign(d) by less than eps^2 / (2 d^2) = 5e-5 relative.
constexpr double kAbsSmoothingDeg = 1e-5;

inline double SmoothAbs(double x) { return std::abs(x); }

template <typename T>
T SmoothAbs(const T& x) {
  using std::abs;
  using std::sqrt;
  const T smooth = sqrt(x * x + kAbsSmoothingDeg * kAbsSmoothingDeg);
  // Shift by a constant: the value becomes |x| exactly, the derivative stays smooth.
  return smooth - (ValueOf(smooth) - abs(ValueOf(x)));
}

// |x| as the model uses it: SmoothAbs (exact values) when smoothing_deg is 0, else the
// smooth sqrt(x^2 + e^2) - e with e = smoothing_deg, a different model (off by up to e
// degrees) for solvers that need second derivatives; see Vehicle::abs_smoothing_deg.
template <typename T>
T ModelAbs(const T& x, double smoothing_deg) {
  using std::sqrt;
  if (smoothing_deg <= 0) return SmoothAbs(x);
  return sqrt(x * x + smoothing_deg * smoothing_deg) - smoothing_deg;
}

// Row-vector times coefficient matrix: sum_k basis[k] * table[k][column].
template <typename T, int Rows, int Cols>
T Fit(const T (&basis)[Rows], const double (&table)[Rows][Cols], int column) {
  T sum = T(0.0);
  for (int k = 0; k < Rows; ++k) sum += basis[k] * table[k][column];
  return sum;
}

template <typename T>
void QuarticBasis(const T& a, T (&basis)[5]) {
  basis[0] = T(1.0);
  for (int k = 1; k < 5; ++k) basis[k] = basis[k - 1] * a;
}

}  // namespace tm4302

// Tables A1-A4: the basic configuration (no deflections).
template <typename T>
struct BasicConfiguration {
  T cx_o, cz_o, cm_o, cn_o;
  auto Tie() { return std::tie(cx_o, cz_o, cm_o, cn_o); }
  auto Tie() const { return std::tie(cx_o, cz_o, cm_o, cn_o); }
};

template <typename T>
T YawingMomentBasic(const T& alpha_deg, const T& beta_deg) {
  using namespace tm4302;
  static const NaturalCubicSpline<7> beta_spline(kCnBetaDeg);
  static const NaturalCubicSpline<9> alpha_spline(kCnAlphaDeg);
  std::array<T, 9> along_beta;
  for (int i = 0; i < 9; ++i) {
    const std::array<double, 7> row = {
        -kCnPositiveBeta[i][2], -kCnPositiveBeta[i][1], -kCnPositiveBeta[i][0], 0.0,
        kCnPositiveBeta[i][0],  kCnPositiveBeta[i][1],  kCnPositiveBeta[i][2]};
    along_beta[i] = beta_spline.Evaluate(row, beta_deg);
  }
  return alpha_spline.Evaluate(along_beta, alpha_deg);
}

template <typename T>
BasicConfiguration<T> BasicCoefficients(const T& alpha_in, const T& beta_in,
                                        double abs_smoothing_deg = 0) {
  using namespace tm4302;
  const T a = Clamp(alpha_in, kAlphaMinDeg, kAlphaMaxDeg);
  const T b = Clamp(beta_in, kBetaMinDeg, kBetaMaxDeg);
  // |b| appears in eq. (13) itself (the fit is even in beta by construction); it is
  // smoothed like the deflections so the Jacobian stays continuous at beta = 0.
  const T abs_b = ModelAbs(b, abs_smoothing_deg);
  T basis[12];
  basis[0] = T(1.0);
  for (int k = 1; k < 7; ++k) basis[k] = basis[k - 1] * a;
  basis[7] = abs_b;
  basis[8] = b * b;
  basis[9] = abs_b * b * b;
  basis[10] = b * b * b * b;
  basis[11] = a * abs_b;
  BasicConfiguration<T> c;
  c.cz_o = -Fit(basis, kBasic, 0);
  c.cm_o = Fit(basis, kBasic, 1);
  c.cx_o = -Fit(basis, kBasic, 2);
  c.cn_o = YawingMomentBasic(a, b);
  return c;
}

// Table A5: symmetric wing flaps (elevator), per degree.
template <typename T>
struct ElevatorDerivatives {
  T cx, cz, cm;
  auto Tie() { return std::tie(cx, cz, cm); }
  auto Tie() const { return std::tie(cx, cz, cm); }
};
template <typename T>
ElevatorDerivatives<T> ElevatorEffect(const T& alpha_deg) {
  using namespace tm4302;
  T basis[5];
  QuarticBasis(Clamp(alpha_deg, kAlphaMinDeg, kAlphaMaxDeg), basis);
  return {-Fit(basis, kElevator, 2), -Fit(basis, kElevator, 0), Fit(basis, kElevator, 1)};
}

// Table A6: differential wing flaps (aileron), per degree (|da| for CX and Cm).
template <typename T>
struct AileronDerivatives {
  T cx_abs, cy, cm_abs, cl, cn;
  auto Tie() { return std::tie(cx_abs, cy, cm_abs, cl, cn); }
  auto Tie() const { return std::tie(cx_abs, cy, cm_abs, cl, cn); }
};
template <typename T>
AileronDerivatives<T> AileronEffect(const T& alpha_deg) {
  using namespace tm4302;
  T basis[5];
  QuarticBasis(Clamp(alpha_deg, kLowAlphaHoldDeg, kAlphaMaxDeg), basis);
  return {-Fit(basis, kAileron, 2), Fit(basis, kAileron, 3), Fit(basis, kAileron, 1),
          Fit(basis, kAileron, 5), Fit(basis, kAileron, 4)};
}

// Table A7: positive (lower) body flaps, per degree; basis [1, a^2, a^4] (eq. 21).
template <typename T>
struct PitchPlaneDerivatives {
  T cx, cz, cm;
  auto Tie() { return std::tie(cx, cz, cm); }
  auto Tie() const { return std::tie(cx, cz, cm); }
};
template <typename T>
PitchPlaneDerivatives<T> PositiveFlapEffect(const T& alpha_deg) {
  using namespace tm4302;
  const T a = Clamp(alpha_deg, kAlphaMinDeg, kAlphaMaxDeg);
  const T a2 = a * a;
  const T basis[3] = {T(1.0), a2, a2 * a2};
  return {-Fit(basis, kPositiveFlap, 2), -Fit(basis, kPositiveFlap, 0),
          Fit(basis, kPositiveFlap, 1)};
}

// Table A8: negative (upper) body flaps, per degree.
template <typename T>
PitchPlaneDerivatives<T> NegativeFlapEffect(const T& alpha_deg) {
  using namespace tm4302;
  T basis[5];
  QuarticBasis(Clamp(alpha_deg, kAlphaMinDeg, kAlphaMaxDeg), basis);
  return {-Fit(basis, kNegativeFlap, 2), -Fit(basis, kNegativeFlap, 0),
          Fit(basis, kNegativeFlap, 1)};
}

// Table A9: differential body flaps, per degree (|ddf| for CX).
template <typename T>
struct LateralDerivatives {
  T cx_abs, cy, cl, cn;
  auto Tie() { return std::tie(cx_abs, cy, cl, cn); }
  auto Tie() const { return std::tie(cx_abs, cy, cl, cn); }
};
template <typename T>
LateralDerivatives<T> DifferentialFlapEffect(const T& alpha_deg) {
  using namespace tm4302;
  T basis[5];
  QuarticBasis(Clamp(alpha_deg, kAlphaMinDeg, kAlphaMaxDeg), basis);
  // Table A9 carries eq. (26)'s first column with its printed sign (model.md section 4).
  return {Fit(basis, kDifferentialFlap, 0), Fit(basis, kDifferentialFlap, 1),
          Fit(basis, kDifferentialFlap, 3), Fit(basis, kDifferentialFlap, 2)};
}

// Table A10: rudder, per degree (|dr| for CX).
template <typename T>
LateralDerivatives<T> RudderEffect(const T& alpha_deg) {
  using namespace tm4302;
  T basis[5];
  QuarticBasis(Clamp(alpha_deg, kLowAlphaHoldDeg, kAlphaMaxDeg), basis);
  return {-Fit(basis, kRudderFit, 2), Fit(basis, kRudderFit, 3),
          Fit(basis, kRudderFit, 5), Fit(basis, kRudderFit, 4)};
}

// Table A11: dynamic derivatives, natural cubic spline in alpha per column.
template <typename T>
struct DampingDerivatives {
  T cmq, cnp, clp, cnr, clr;
  auto Tie() { return std::tie(cmq, cnp, clp, cnr, clr); }
  auto Tie() const { return std::tie(cmq, cnp, clp, cnr, clr); }
};
template <typename T>
DampingDerivatives<T> DampingDerivativesAt(const T& alpha_deg) {
  using namespace tm4302;
  static const NaturalCubicSpline<11> spline(kDampingAlphaDeg);
  return {spline.Evaluate(kCmq, alpha_deg), spline.Evaluate(kCnp, alpha_deg),
          spline.Evaluate(kClp, alpha_deg), spline.Evaluate(kCnr, alpha_deg),
          spline.Evaluate(kClr, alpha_deg)};
}

// The terms of eqs. (1)-(6) that depend on alpha alone (Tables A4-A11).
template <typename T>
struct AlphaTerms {
  ElevatorDerivatives<T> e;
  AileronDerivatives<T> a;
  PitchPlaneDerivatives<T> fp, fm;
  LateralDerivatives<T> df, r;
  DampingDerivatives<T> k;  // with damping only
};

template <typename T>
AlphaTerms<T> AlphaTermsAt(const T& alpha_deg, bool damping) {
  AlphaTerms<T> t{ElevatorEffect(alpha_deg),         AileronEffect(alpha_deg),
                  PositiveFlapEffect(alpha_deg),      NegativeFlapEffect(alpha_deg),
                  DifferentialFlapEffect(alpha_deg), RudderEffect(alpha_deg),
                  {}};
  if (damping) t.k = DampingDerivativesAt(alpha_deg);
  return t;
}

// For a Jet argument, the alpha-only terms and the basic configuration are evaluated on
// Jets as wide as their own inputs (1 and 2) and carried to the caller's width by the
// chain rule (NarrowJet, aero/scalar.h): a 24-wide Jet through every table cost about
// half of a 6DOF right-hand side's derivatives (bench/aero_bench). Values are those of
// the double evaluation either way; derivatives equal the wide ones to rounding.
template <typename T>
AlphaTerms<T> AlphaTermsOf(const T& alpha_deg, bool damping) {
  if constexpr (NarrowJet<T, 1>::kIsJet) {
    using One = typename NarrowJet<T, 1>::type;
    const AlphaTerms<One> n = AlphaTermsAt(One(alpha_deg.a, 0), damping);
    AlphaTerms<T> t;
    LiftMembers(n.e, &t.e, alpha_deg);
    LiftMembers(n.a, &t.a, alpha_deg);
    LiftMembers(n.fp, &t.fp, alpha_deg);
    LiftMembers(n.fm, &t.fm, alpha_deg);
    LiftMembers(n.df, &t.df, alpha_deg);
    LiftMembers(n.r, &t.r, alpha_deg);
    if (damping) LiftMembers(n.k, &t.k, alpha_deg);
    return t;
  } else {
    return AlphaTermsAt(alpha_deg, damping);
  }
}

template <typename T>
BasicConfiguration<T> BasicCoefficientsOf(const T& alpha_deg, const T& beta_deg,
                                          double abs_smoothing_deg) {
  if constexpr (NarrowJet<T, 2>::kIsJet) {
    using Two = typename NarrowJet<T, 2>::type;
    const BasicConfiguration<Two> n =
        BasicCoefficients(Two(alpha_deg.a, 0), Two(beta_deg.a, 1), abs_smoothing_deg);
    BasicConfiguration<T> c;
    LiftMembers(n, &c, alpha_deg, beta_deg);
    return c;
  } else {
    return BasicCoefficients(alpha_deg, beta_deg, abs_smoothing_deg);
  }
}

// Total body-axis coefficients, eqs. (1)-(6). Deflections in degrees in the order of
// Surface. `rates` enables the Table A11 damping terms; pass nullptr for none.
// abs_smoothing_deg > 0 replaces |beta|, |d_a|, |d_df|, |d_r| by ModelAbs (not TM-4302).
template <typename T>
AeroCoefficients<T> BodyCoefficients(const T& alpha_deg, const T& beta_deg,
                                     const std::array<T, kNumSurfaces>& deflections_deg,
                                     const BodyRates<T>* rates = nullptr,
                                     double abs_smoothing_deg = 0) {
  using tm4302::ModelAbs;
  const SurfaceCombinations<T> d = CombineSurfaces(deflections_deg);
  const BasicConfiguration<T> basic =
      BasicCoefficientsOf(alpha_deg, beta_deg, abs_smoothing_deg);
  const AlphaTerms<T> terms = AlphaTermsOf(alpha_deg, rates != nullptr);
  const ElevatorDerivatives<T>& e = terms.e;
  const AileronDerivatives<T>& a = terms.a;
  const PitchPlaneDerivatives<T>& fp = terms.fp;
  const PitchPlaneDerivatives<T>& fm = terms.fm;
  const LateralDerivatives<T>& df = terms.df;
  const LateralDerivatives<T>& r = terms.r;
  const T beta = Clamp(beta_deg, tm4302::kBetaMinDeg, tm4302::kBetaMaxDeg);
  const T abs_da = ModelAbs(d.aileron, abs_smoothing_deg);
  const T abs_ddf = ModelAbs(d.differential_flap, abs_smoothing_deg);
  const T abs_dr = ModelAbs(d.rudder, abs_smoothing_deg);

  AeroCoefficients<T> c;
  c.cx = basic.cx_o + e.cx * d.elevator + a.cx_abs * abs_da + fp.cx * d.positive_flap +
         fm.cx * d.negative_flap + df.cx_abs * abs_ddf + r.cx_abs * abs_dr;
  c.cy = tm4302::kCYbeta * beta + a.cy * d.aileron + df.cy * d.differential_flap +
         r.cy * d.rudder;
  c.cz =
      basic.cz_o + e.cz * d.elevator + fp.cz * d.positive_flap + fm.cz * d.negative_flap;
  c.cl = tm4302::kClbeta * beta + a.cl * d.aileron + df.cl * d.differential_flap +
         r.cl * d.rudder;
  c.cm = basic.cm_o + e.cm * d.elevator + a.cm_abs * abs_da + fp.cm * d.positive_flap +
         fm.cm * d.negative_flap;
  c.cn = basic.cn_o + a.cn * d.aileron + df.cn * d.differential_flap + r.cn * d.rudder;

  if (rates != nullptr) {
    const DampingDerivatives<T>& k = terms.k;
    const T p_hat = rates->p * rates->span / (2.0 * rates->airspeed);
    const T q_hat = rates->q * rates->chord / (2.0 * rates->airspeed);
    const T r_hat = rates->r * rates->span / (2.0 * rates->airspeed);
    c.cl += k.clp * p_hat + k.clr * r_hat;
    c.cm += k.cmq * q_hat;
    c.cn += k.cnp * p_hat + k.cnr * r_hat;
  }
  return c;
}

}  // namespace ttc::aero

#endif  // TTC_AERO_TM4302_H_
