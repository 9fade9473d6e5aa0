// Natural cubic spline on fixed, uneven knots (model.md section 4: Tables A4, A11).
//
// On knot interval [x_i, x_i+1] of width h_i the spline is
//   S(x) = M_i (x_i+1 - x)^3 / (6 h_i) + M_i+1 (x - x_i)^3 / (6 h_i)
//        + (y_i / h_i - M_i h_i / 6) (x_i+1 - x) + (y_i+1 / h_i - M_i+1 h_i / 6) (x -
//        x_i)
// with second derivatives M solving the tridiagonal system and M_0 = M_n-1 = 0.
// M is linear in the data y, so the map y -> M is precomputed once per knot set; that
// lets the same spline interpolate data that are themselves Jets (the second stage of
// the tensor-product spline for Cn,o). Outside the knots the edge value is held.
#ifndef TTC_AERO_NATURAL_CUBIC_SPLINE_H_
#define TTC_AERO_NATURAL_CUBIC_SPLINE_H_

#include <Eigen/Dense>
#include <array>
#include <cassert>

#include "aero/scalar.h"

namespace ttc::aero {

template <int N>
class NaturalCubicSpline {
  static_assert(N >= 3, "a natural cubic spline needs at least three knots");

 public:
  explicit NaturalCubicSpline(const std::array<double, N>& knots) : knots_(knots) {
    for (int i = 0; i + 1 < N; ++i) {
      assert(knots_[i + 1] > knots_[i]);
    }
    // Interior equations: h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1}
    //   = 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1}),  M_0 = M_{N-1} = 0.
    Eigen::Matrix<double, N, N> lhs = Eigen::Matrix<double, N, N>::Zero();
    Eigen::Matrix<double, N, N> rhs = Eigen::Matrix<double, N, N>::Zero();
    lhs(0, 0) = 1.0;
    lhs(N - 1, N - 1) = 1.0;
    for (int i = 1; i + 1 < N; ++i) {
      const double h0 = knots_[i] - knots_[i - 1];
      const double h1 = knots_[i + 1] - knots_[i];
      lhs(i, i - 1) = h0;
      lhs(i, i) = 2.0 * (h0 + h1);
      lhs(i, i + 1) = h1;
      rhs(i, i + 1) = 6.0 / h1;
      rhs(i, i) = -6.0 / h1 - 6.0 / h0;
      rhs(i, i - 1) = 6.0 / h0;
    }
    second_derivative_map_ = lhs.fullPivLu().solve(rhs);
  }

  const std::array<double, N>& knots() const { return knots_; }

  // Value at x of the spline through (knots, y). Y may be double or a Jet type.
  template <typename T, typename Y>
  T Evaluate(const std::array<Y, N>& y, const T& x_in) const {
    const T x = Clamp(x_in, knots_[0], knots_[N - 1]);
    const double xv = ValueOf(x);
    int i = 0;
    while (i < N - 2 && xv >= knots_[i + 1]) ++i;
    Y m0 = Y(0.0), m1 = Y(0.0);
    for (int j = 0; j < N; ++j) {
      m0 += second_derivative_map_(i, j) * y[j];
      m1 += second_derivative_map_(i + 1, j) * y[j];
    }
    const double h = knots_[i + 1] - knots_[i];
    const T left = knots_[i + 1] - x;
    const T right = x - knots_[i];
    return m0 * (left * left * left) / (6.0 * h) +
           m1 * (right * right * right) / (6.0 * h) + (y[i] / h - m0 * h / 6.0) * left +
           (y[i + 1] / h - m1 * h / 6.0) * right;
  }

 private:
  std::array<double, N> knots_;
  Eigen::Matrix<double, N, N> second_derivative_map_;
};

}  // namespace ttc::aero

#endif  // TTC_AERO_NATURAL_CUBIC_SPLINE_H_
