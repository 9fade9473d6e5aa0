// Test problem: rates are the derivative of a known quintic in time, so that nodes set to
// that quintic make every group's Hermite quintic equal to it; controls a known quartic.
#ifndef TTC_TESTS_POLYNOMIAL_PROBLEM_H_
#define TTC_TESTS_POLYNOMIAL_PROBLEM_H_

#include <array>

#include "src/transcription/problem_spec.h"
#include "src/transcription/variable_layout.h"

namespace ttc::testing_problems {

struct PolynomialProblem {
  ProblemSpec spec_;
  std::array<double, 6> c = {0.3, -1.2, 0.7, 0.25, -0.4, 0.15};
  PolynomialProblem() {
    spec_.groups = {{"slow", {{"a", {}, 1.0}, {"b", {}, 1.0}}},
                    {"fast", {{"c", {}, 1.0}}}};
    spec_.controls = {{"u", {}, 1.0}};
  }
  const ProblemSpec& spec() const { return spec_; }
  double P(double t, int k) const {  // k-th state: scaled copies of one quintic
    double v = 0;
    for (int i = 5; i >= 0; --i) v = v * t + c[i] * (1 + k);
    return v;
  }
  template <typename T>
  void Rates(const T* /*x*/, const T* /*u*/, const T& t, T* xdot) const {
    for (int k = 0; k < 3; ++k) {
      T d = T(0.0);
      for (int i = 5; i >= 1; --i) d = d * t + double(i) * c[i] * (1 + k);
      xdot[k] = d;
    }
  }
};

inline double Quartic(double t) {
  return 1.0 - 0.5 * t + 0.3 * t * t - 0.2 * t * t * t + 0.05 * t * t * t * t;
}

// Every node at the quintic, every control point at the quartic, final time T.
inline void FillExact(const PolynomialProblem& problem, double T,
                      VariableLayout* layout) {
  *layout->final_time() = T;
  for (int g = 0; g < layout->num_groups(); ++g) {
    const int first = problem.spec().first_state_of_group(g);
    for (int n = 0; n < layout->grid(g).num_nodes(); ++n) {
      for (int k = 0; k < layout->num_states(g); ++k) {
        layout->state(g, n)[k] = problem.P(layout->grid(g).node_tau[n] * T, first + k);
      }
    }
  }
  for (int p = 0; p < layout->num_control_points(); ++p) {
    layout->control(p)[0] = Quartic(layout->control_grid().control_tau[p] * T);
  }
}

}  // namespace ttc::testing_problems

#endif  // TTC_TESTS_POLYNOMIAL_PROBLEM_H_
