// Fifth-degree Gauss-Lobatto weights on one segment, in the local coordinate
// s = (t - t_i) / h in [0, 1] (model.md section 6). Computed once, used everywhere.
//
// Inside a segment the states follow the quintic p with p and p' = f matching at the
// nodes s = 0, 1/2, 1:  p(s) = sum_j V_j(s) x_j + h sum_j S_j(s) f_j.
// The collocation points are s_a = 1/2 - sqrt(21)/14 and s_b = 1/2 + sqrt(21)/14.
// Controls follow the quartic through the five control points s = 0, s_a, 1/2, s_b, 1.
#ifndef TTC_SRC_TRANSCRIPTION_COLLOCATION_WEIGHTS_H_
#define TTC_SRC_TRANSCRIPTION_COLLOCATION_WEIGHTS_H_

#include <array>
#include <cmath>

namespace ttc {

constexpr double kSqrt21 = 4.58257569495584000659;  // sqrt(21)
constexpr double kCollocationA = 0.5 - kSqrt21 / 14.0;
constexpr double kCollocationB = 0.5 + kSqrt21 / 14.0;
// Local positions of a segment's nodes, and of its control points (nodes + collocation).
constexpr std::array<double, 3> kNodeS = {0.0, 0.5, 1.0};
constexpr std::array<double, 5> kControlPointS = {0.0, kCollocationA, 0.5, kCollocationB,
                                                  1.0};

// Weights of the Hermite quintic at one local position s.
struct HermiteWeights {
  std::array<double, 3> value;  // multiply x_j
  std::array<double, 3> slope;  // multiply h f_j
};
HermiteWeights QuinticHermiteWeights(double s);

// Weights of the quartic through the five control points at local position s.
std::array<double, 5> QuarticControlWeights(double s);

// The defects of the paper's eqs. (9) and (10) are
//   C = sum_j kDefectState[c][j] x_j + h (sum_j kDefectRate[c][j] f_j + 98/360 f_c),
// c = a, b; they vanish for every quintic state history.
struct DefectWeights {
  std::array<double, 3> state;
  std::array<double, 3> node_rate;
  double collocation_rate;
};
constexpr DefectWeights kDefectA = {
    {(32 * kSqrt21 + 180) / 360, -64 * kSqrt21 / 360, (32 * kSqrt21 - 180) / 360},
    {(9 + kSqrt21) / 360, 64.0 / 360, (9 - kSqrt21) / 360},
    98.0 / 360};
constexpr DefectWeights kDefectB = {
    {(-32 * kSqrt21 + 180) / 360, 64 * kSqrt21 / 360, (-32 * kSqrt21 - 180) / 360},
    {(9 - kSqrt21) / 360, 64.0 / 360, (9 + kSqrt21) / 360},
    98.0 / 360};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_COLLOCATION_WEIGHTS_H_
