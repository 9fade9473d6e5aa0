// A two-rate problem with closed-form costates, shared by the multiplier and SQP tests:
//   slow group: y' = (x^2 + u^2) / 2,  y(0) = 0      (objective: min y(T))
//   fast group: x' = u,                x(0) = 1,  x(T) free,  T = 1 fixed.
// Pontryagin (H = p_y (x^2 + u^2) / 2 + p_x u): p_y' = 0 and p_y(T) = 1, so p_y = 1;
// dH/du = 0 gives u = -p_x; p_x' = -x, x' = -p_x, so x'' = x with x(0) = 1 and
// p_x(T) = 0 (x(T) free):
//   x(t) = cosh(1 - t) / cosh(1),  p_x(t) = sinh(1 - t) / cosh(1),  u = -p_x.
#ifndef TTC_TESTS_QUADRATIC_COST_PROBLEM_H_
#define TTC_TESTS_QUADRATIC_COST_PROBLEM_H_

#include <cmath>

#include "src/transcription/problem_spec.h"

namespace ttc {

struct QuadraticCost {
  ProblemSpec spec_;
  // `scale`: the characteristic sizes of y, x, u and T are 5, 2, 0.5, 3 times it.
  explicit QuadraticCost(double u_lower = -10.0, double scale = 0.0) {
    const auto size = [scale](double k) { return scale > 0 ? k * scale : 1.0; };
    spec_.name = "quadratic-cost";
    spec_.groups = {{"slow", {{"y", {}, size(5)}}}, {"fast", {{"x", {}, size(2)}}}};
    spec_.controls = {{"u", {u_lower, 10.0}, size(0.5)}};
    spec_.initial_conditions = {{0, 0.0}, {1, 1.0}};
    spec_.final_time = {"T", {1.0, 1.0}, size(3)};
    spec_.objective_state = 0;
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T& /*t*/, T* xdot) const {
    xdot[0] = 0.5 * (x[1] * x[1] + u[0] * u[0]);
    xdot[1] = u[0];
  }
  template <typename T>
  void PathConstraints(const T* /*x*/, const T* /*u*/, const T& /*t*/, T* /*g*/) const {}
  template <typename T>
  void TerminalConstraints(const T* /*x*/, T* /*g*/) const {}
  static double X(double t) { return std::cosh(1 - t) / std::cosh(1.0); }
  static double Px(double t) { return std::sinh(1 - t) / std::cosh(1.0); }
};

}  // namespace ttc

#endif  // TTC_TESTS_QUADRATIC_COST_PROBLEM_H_
