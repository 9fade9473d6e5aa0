// The paper's HL-20 approach-and-landing problem (section III; model.md section 5) as a
// transcription problem: state groups, controls, bounds, boundary conditions, path and
// terminal constraints, and the templated equations of motion.
#ifndef TTC_PROBLEMS_HL20_HL20_PROBLEM_H_
#define TTC_PROBLEMS_HL20_HL20_PROBLEM_H_

#include <cmath>
#include <string>

#include "problems/hl20/dynamics.h"
#include "src/transcription/problem_spec.h"

namespace ttc::hl20 {

// Characteristic sizes (Betts, ch. 4): each quantity divided by its scale is of order
// one over the trajectory, and residuals are divided by the scale of their quantity
// (residuals/collocation_residuals.h). Defects are rate errors made dimensionless with
// the state's scale and final_time's scale (100 s): a scaled defect of 1e-6 is an error
// of 1e-5 m/s in dh/dt, 1e-11 rad/s in dphi/dt, 1e-6 m/s^2 in dV/dt.
struct Hl20Scales {
  double altitude = 1000.0;        // m
  double angle_position = 1e-3;    // rad of latitude or longitude (the span is 1.7e-3)
  double speed = 100.0;            // m/s
  double flight_path_angle = 0.1;  // rad
  double azimuth = 1.0;            // rad
  double body_rate = 0.1;          // rad/s (bounds +-0.087)
  double quaternion = 1.0;
  double control = 1.0;      // rad
  double alpha = 0.1;        // rad, path: alpha bounds
  double beta = 0.1;         // rad, path: beta bounds (the database's range)
  double gamma_rate = 0.01;  // rad/s, path: d(gamma)/dt >= 0
  double quaternion_norm = 0.01;
  double sink_rate = 1.0;         // m/s, terminal
  double final_time = 100.0;      // s
  double objective_bound = 1e-3;  // m/s, the homotopy bound on V(tf)
};

class Hl20Problem {
 public:
  static constexpr int kPathAlpha = 0, kPathGammaRate = 1, kPathQuaternionNorm = 2,
                       kPathBeta = 3;
  // |beta| at the path points: 0.1 deg inside TM-4302's data range (|beta| <= 10 deg),
  // so that the interpolants between the path points stay inside it too (measured:
  // up to 0.054 deg past the path points' value at 6/24, docs/aero-range.md).
  static constexpr double kBetaPathLimitDeg = 9.9;
  // The paper's three path constraints come first; beta's is not the paper's.
  static constexpr int kPaperPathConstraints = 3;
  static constexpr int kValidityAlpha = 0, kValidityBeta = 1;

  explicit Hl20Problem(const Vehicle& vehicle = {}, const Hl20Scales& scales = {})
      : vehicle_(vehicle) {
    const double d = kRadPerDeg;
    const Hl20Scales& s = scales;
    spec_.name = "hl20-approach-landing";
    spec_.groups = {{"translational",
                     {{"h", {0.0, 10000.0}, s.altitude},
                      {"phi", {0.0, 50 * d}, s.angle_position},
                      {"lambda", {0.0, 50 * d}, s.angle_position},
                      {"V", {0.1, 500.0}, s.speed},
                      {"gamma", {-90 * d, 0.0}, s.flight_path_angle},
                      {"psi", {0.0, 180 * d}, s.azimuth}}},
                    {"rotational",
                     {{"wx", {-5 * d, 5 * d}, s.body_rate},
                      {"wy", {-5 * d, 5 * d}, s.body_rate},
                      {"wz", {-5 * d, 5 * d}, s.body_rate},
                      {"e1", {-1.0, 1.0}, s.quaternion},
                      {"e2", {-1.0, 1.0}, s.quaternion},
                      {"e3", {-1.0, 1.0}, s.quaternion},
                      {"e4", {-1.0, 1.0}, s.quaternion}}}};
    spec_.controls = {
        {"d_bful", {-60 * d, 0.0}, s.control},   {"d_bfur", {-60 * d, 0.0}, s.control},
        {"d_bfll", {0.0, 60 * d}, s.control},    {"d_bflr", {0.0, 60 * d}, s.control},
        {"d_wfl", {-30 * d, 30 * d}, s.control}, {"d_wfr", {-30 * d, 30 * d}, s.control},
        {"d_r", {-30 * d, 30 * d}, s.control}};
    spec_.path_constraints = {
        {"alpha", {0.0, 15 * d}, s.alpha},
        {"gamma_rate", {0.0, kUnbounded}, s.gamma_rate},
        {"quaternion_norm", {0.98, 1.02}, s.quaternion_norm},
        {"beta", {-kBetaPathLimitDeg * d, kBetaPathLimitDeg * d}, s.beta}};
    spec_.paper_path_constraints = kPaperPathConstraints;
    // Outside the data TM-4302's fits were made from, aero/tm4302.h holds the edge
    // value: a plateau of the implementation, not of the vehicle.
    const std::string database = "NASA TM-4302 data range (aero/tm4302.h clamps outside)";
    spec_.model_validity = {
        {"alpha_deg", {aero::tm4302::kAlphaMinDeg, aero::tm4302::kAlphaMaxDeg}, database},
        {"beta_deg", {aero::tm4302::kBetaMinDeg, aero::tm4302::kBetaMaxDeg}, database}};
    spec_.terminal_constraints = {{"sink_rate", {-1.0, 0.0}, s.sink_rate}};
    spec_.initial_conditions = {{kPhi, 20 * d}, {kLambda, 20 * d}, {kPsi, 0.0}};
    spec_.final_conditions = {
        {kPhi, 20.1 * d}, {kLambda, 20.1 * d}, {kPsi, 90 * d}, {kH, 0.0}};
    spec_.final_time = {"T", {1.0, 1000.0}, s.final_time};
    spec_.objective_state = kV;  // minimize the touchdown velocity
    spec_.objective_bound_scale = s.objective_bound;
  }

  // The equations of motion and path constraints do not depend on time
  // (IsTimeInvariant): their local Jets are 20 wide, not 24.
  static constexpr bool kTimeInvariant = true;

  const ProblemSpec& spec() const { return spec_; }
  ProblemSpec& mutable_spec() { return spec_; }
  const Vehicle& vehicle() const { return vehicle_; }
  // The same problem (spec as it stands) with |x| smoothed to e deg (Vehicle::
  // abs_smoothing_deg): an easier model for model continuation.
  Hl20Problem WithAbsSmoothing(double e_deg) const {
    Hl20Problem smoothed = *this;
    smoothed.vehicle_.abs_smoothing_deg = e_deg;
    return smoothed;
  }

  template <typename T>
  void Rates(const T* x, const T* u, const T& /*t*/, T* xdot) const {
    StateRates(vehicle_, x, u, xdot);
  }

  // alpha, d(gamma)/dt (eq. 5), |e| and beta.
  template <typename T>
  void PathConstraints(const T* x, const T* u, const T& /*t*/, T* g) const {
    using std::sqrt;
    const FlightCondition<T> fc = EvaluateFlightCondition(vehicle_, x, u);
    T xdot[kNumTranslationalStates];
    TranslationalRates(vehicle_, x, fc, xdot);
    g[kPathAlpha] = fc.alpha;
    g[kPathGammaRate] = xdot[kGamma];
    g[kPathQuaternionNorm] =
        sqrt(x[kE1] * x[kE1] + x[kE2] * x[kE2] + x[kE3] * x[kE3] + x[kE4] * x[kE4]);
    g[kPathBeta] = fc.beta;
  }

  // alpha and beta in degrees, the aerodynamic database's inputs (spec().model_validity).
  template <typename T>
  void ModelValidityQuantities(const T* x, const T* /*u*/, const T& /*t*/, T* v) const {
    const AerodynamicAngles<T> angles = AnglesFromStates(x[kGamma], x[kPsi], x + kE1);
    v[kValidityAlpha] = angles.alpha * kDegPerRad;
    v[kValidityBeta] = angles.beta * kDegPerRad;
  }

  // Sink rate V(tf) sin(gamma(tf)).
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    using std::sin;
    g[0] = x[kV] * sin(x[kGamma]);
  }

 private:
  Vehicle vehicle_;
  ProblemSpec spec_;
};

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_PROBLEM_H_
