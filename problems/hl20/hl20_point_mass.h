// A point-mass (3DOF) version of the HL-20 problem, used as the first stage of a solve
// (solve-strategy.md): the translational states of eqs. (1)-(6) with alpha and bank as
// controls, beta = 0, and the lift and drag of the maximum-lift pitch trim at that
// alpha (problems/hl20/trim.h) as a natural cubic spline in alpha.
#ifndef TTC_PROBLEMS_HL20_HL20_POINT_MASS_H_
#define TTC_PROBLEMS_HL20_HL20_POINT_MASS_H_

#include <array>
#include <cmath>

#include "aero/atmosphere.h"
#include "aero/natural_cubic_spline.h"
#include "problems/hl20/hl20_problem.h"
#include "problems/hl20/trim.h"

namespace ttc::hl20 {

// Trimmed lift and drag coefficients on alpha = -2 .. 20 deg, 1 deg apart.
class TrimmedPolar {
 public:
  static constexpr int kPoints = 23;
  TrimmedPolar() : spline_(Knots()) {
    for (int k = 0; k < kPoints; ++k) {
      const TrimResult t = MaximumLiftPitchTrim(Knots()[k]);
      cl_[k] = t.cl;
      cd_[k] = t.cd;
    }
  }
  template <typename T>
  T Lift(const T& alpha_deg) const {
    return spline_.Evaluate(cl_, alpha_deg);
  }
  template <typename T>
  T Drag(const T& alpha_deg) const {
    return spline_.Evaluate(cd_, alpha_deg);
  }

 private:
  static std::array<double, kPoints> Knots() {
    std::array<double, kPoints> k;
    for (int i = 0; i < kPoints; ++i) k[i] = -2.0 + i;
    return k;
  }
  aero::NaturalCubicSpline<kPoints> spline_;
  std::array<double, kPoints> cl_, cd_;
};

class Hl20PointMassProblem {
 public:
  explicit Hl20PointMassProblem(const Hl20Problem& full) : vehicle_(full.vehicle()) {
    const ProblemSpec& f = full.spec();
    spec_.name = "hl20-point-mass";
    spec_.groups = {f.groups[0]};
    spec_.controls = {{"alpha", f.path_constraints[Hl20Problem::kPathAlpha].bounds, 0.1},
                      {"sigma", {-80 * kRadPerDeg, 80 * kRadPerDeg}, 1.0}};
    spec_.path_constraints = {f.path_constraints[Hl20Problem::kPathGammaRate]};
    spec_.terminal_constraints = f.terminal_constraints;
    for (const FixedState& c : f.initial_conditions) {
      if (c.state < kNumTranslationalStates) spec_.initial_conditions.push_back(c);
    }
    for (const FixedState& c : f.final_conditions) {
      if (c.state < kNumTranslationalStates) spec_.final_conditions.push_back(c);
    }
    spec_.final_time = f.final_time;
  }

  const ProblemSpec& spec() const { return spec_; }
  ProblemSpec& mutable_spec() { return spec_; }

  // Eqs. (1)-(6) with beta = 0: Y = 0, L and D from the trimmed polar.
  template <typename T>
  void Rates(const T* x, const T* u, const T& /*t*/, T* xdot) const {
    FlightCondition<T> fc;
    Forces(x, u, &fc);
    TranslationalRates(vehicle_, x, fc, xdot);
  }
  template <typename T>
  void PathConstraints(const T* x, const T* u, const T& /*t*/, T* g) const {
    FlightCondition<T> fc;
    Forces(x, u, &fc);
    T xdot[kNumTranslationalStates];
    TranslationalRates(vehicle_, x, fc, xdot);
    g[0] = xdot[kGamma];
  }
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    using std::sin;
    g[0] = x[kV] * sin(x[kGamma]);
  }

 private:
  template <typename T>
  void Forces(const T* x, const T* u, FlightCondition<T>* fc) const {
    static const TrimmedPolar polar;
    const T qs =
        0.5 * aero::Ussa76Density(x[kH]) * x[kV] * x[kV] * vehicle_.reference_area;
    fc->alpha = u[0];
    fc->beta = T(0.0);
    fc->sigma = u[1];
    fc->lift = polar.Lift(T(u[0] * kDegPerRad)) * qs;
    fc->drag = polar.Drag(T(u[0] * kDegPerRad)) * qs;
    fc->side = T(0.0);
  }

  Vehicle vehicle_;
  ProblemSpec spec_;
};

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_POINT_MASS_H_
