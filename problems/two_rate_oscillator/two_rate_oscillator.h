// A small two-timescale problem with a closed-form solution, for testing the multi-rate
// transcription: a slow state driven by a fast oscillator, and a fast state driven by
// the slow one, so both cross-grid interpolations matter.
//   x'  = u + eps y1          (slow)
//   y1' = omega y2,  y2' = -omega y1,  w' = x          (fast)
// With x(0) = x0, y1(0) = 1, y2(0) = 0, w(0) = 0 and constant u = u0:
//   y1 = cos(omega t), y2 = -sin(omega t),
//   x  = x0 + u0 t + (eps / omega) sin(omega t),
//   w  = x0 t + u0 t^2 / 2 + (eps / omega^2) (1 - cos(omega t)).
#ifndef TTC_PROBLEMS_TWO_RATE_OSCILLATOR_TWO_RATE_OSCILLATOR_H_
#define TTC_PROBLEMS_TWO_RATE_OSCILLATOR_TWO_RATE_OSCILLATOR_H_

#include <cmath>

#include "src/transcription/problem_spec.h"

namespace ttc {

class TwoRateOscillator {
 public:
  double omega = 20.0, eps = 0.5, x0 = 0.3, u0 = 1.0, final_time = 2.0;

  TwoRateOscillator() {
    spec_.name = "two-rate-oscillator";
    spec_.groups = {
        {"slow", {{"x", {-10, 10}, 1.0}}},
        {"fast", {{"y1", {-2, 2}, 1.0}, {"y2", {-2, 2}, 1.0}, {"w", {-10, 10}, 1.0}}}};
    spec_.controls = {{"u", {u0, u0}, 1.0}};
    spec_.path_constraints = {{"y1^2+y2^2", {0.5, 1.5}, 1.0}};
    spec_.terminal_constraints = {{"w(T)", {-100, 100}, 1.0}};
    spec_.initial_conditions = {{0, x0}, {1, 1.0}, {2, 0.0}, {3, 0.0}};
    spec_.final_time = {"T", {final_time, final_time}, 1.0};
  }

  const ProblemSpec& spec() const { return spec_; }

  template <typename T>
  void Rates(const T* x, const T* u, const T& /*t*/, T* xdot) const {
    xdot[0] = u[0] + eps * x[1];
    xdot[1] = omega * x[2];
    xdot[2] = -omega * x[1];
    xdot[3] = x[0];
  }
  template <typename T>
  void PathConstraints(const T* x, const T* /*u*/, const T& /*t*/, T* g) const {
    g[0] = x[1] * x[1] + x[2] * x[2];
  }
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    g[0] = x[3];
  }

  // The closed-form solution at time t, full state (x, y1, y2, w).
  void Exact(double t, double* state) const {
    state[0] = x0 + u0 * t + eps / omega * std::sin(omega * t);
    state[1] = std::cos(omega * t);
    state[2] = -std::sin(omega * t);
    state[3] =
        x0 * t + 0.5 * u0 * t * t + eps / (omega * omega) * (1 - std::cos(omega * t));
  }

 private:
  ProblemSpec spec_;
};

}  // namespace ttc

#endif  // TTC_PROBLEMS_TWO_RATE_OSCILLATOR_TWO_RATE_OSCILLATOR_H_
