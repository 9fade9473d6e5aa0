#include "src/transcription/collocation_weights.h"

#include <Eigen/Dense>

namespace ttc {
namespace {

// Inverse of the 6x6 Hermite interpolation system on the monomials 1, s, ..., s^5 with
// unknowns ordered (x_0, x_1/2, x_1, h f_0, h f_1/2, h f_1).
const Eigen::Matrix<double, 6, 6>& HermiteInverse() {
  static const Eigen::Matrix<double, 6, 6> inverse = [] {
    Eigen::Matrix<double, 6, 6> m;
    for (int j = 0; j < 3; ++j) {
      const double s = kNodeS[j];
      for (int k = 0; k < 6; ++k) {
        m(j, k) = std::pow(s, k);
        m(3 + j, k) = k == 0 ? 0.0 : k * std::pow(s, k - 1);
      }
    }
    return Eigen::Matrix<double, 6, 6>(m.inverse());
  }();
  return inverse;
}

}  // namespace

HermiteWeights QuinticHermiteWeights(double s) {
  Eigen::Matrix<double, 1, 6> monomials;
  for (int k = 0; k < 6; ++k) monomials(k) = std::pow(s, k);
  // p(s) = monomials * coefficients, coefficients = inverse * data.
  HermiteWeights out;
  const Eigen::Matrix<double, 1, 6> weights = monomials * HermiteInverse();
  for (int j = 0; j < 3; ++j) {
    out.value[j] = weights(j);
    out.slope[j] = weights(3 + j);
  }
  return out;
}

std::array<double, 5> QuarticControlWeights(double s) {
  std::array<double, 5> w;
  for (int j = 0; j < 5; ++j) {
    double l = 1.0;
    for (int k = 0; k < 5; ++k) {
      if (k != j) l *= (s - kControlPointS[k]) / (kControlPointS[j] - kControlPointS[k]);
    }
    w[j] = l;
  }
  return w;
}

}  // namespace ttc
