// The homotopy's tangent predictor (issue 15 item 2, docs/objective-step.md): at a
// feasible point, a step along the objective gradient projected on the tangent space
// of the active constraints, d = -(grad f + J_A^T lambda), from the least-squares
// multipliers of src/check/multipliers.h (the same least-squares solve; its residual is
// that projection, so J_A d = 0 to first order). In the scaled variables y = x / s_x
// and f = V(T) / s_V the linearized objective falls by alpha |d|^2 along alpha d;
// alpha is chosen so that it falls by the homotopy's bound step. The Levenberg-Marquardt
// corrector under the lowered bound (RunHomotopy) then starts near the feasible manifold
// at the lower V(T) instead of at the old point.
#ifndef TTC_SRC_SOLVE_TANGENT_STEP_H_
#define TTC_SRC_SOLVE_TANGENT_STEP_H_

#include <algorithm>
#include <cmath>

#include "src/check/multipliers.h"

namespace ttc {

struct TangentStepSettings {
  // Stop (certified) when the multipliers' stationarity (scaled, multipliers.h) at an
  // accepted point is at most this.
  double stationarity_tolerance = 1e-6;
  // A step aims at most at this fraction of the decrease of V(T) left to the optimum,
  // as estimated by EstimatedDecreaseLeft (aiming past the optimum costs a failed step).
  double gap_fraction = 0.5;
  // Stop (bracketed) when a step of at most this, in units of the objective state's
  // scale, fails; the step halves on each failure.
  double min_step = 1e-5;
  MultiplierOptions multipliers;
};

struct TangentPrediction {
  double stationarity = 0;      // at the point before the move
  double alpha = 0;             // step length along d, scaled variables
  int clipped = 0;              // components held at a variable bound
  double estimate_seconds = 0;  // the multiplier estimate's time
};

// |d_y|^2 = |grad f + J_A^T lambda|^2, scaled: the rate at which f falls along d.
inline double ProjectedGradientSquaredNorm(const MultiplierEstimate& m) {
  double sum = 0;
  for (double s : m.stationarity_residual) sum += s * s;
  return sum;
}

// The decrease of the objective left to a minimum, estimated from two accepted points
// `decrease` apart with projected-gradient squared norms `before` and `after`: on a
// quadratic along the projected gradient with one curvature, f - f* = |d|^2 / (2 c)
// is proportional to |d|^2, so left = decrease x after / (before - after). Returns -1
// when it cannot tell (no previous point, or |d| did not fall).
inline double EstimatedDecreaseLeft(double decrease, double before, double after) {
  if (!(decrease > 0) || !(before > after) || !(after >= 0)) return -1;
  return decrease * after / (before - after);
}

// Moves the free components of the estimate's columns by alpha d_x (d_x = s_x d_y),
// alpha such that the linearized V(T) falls by `decrease` (own units), each component
// clipped to its bounds. Returns what it did; alpha = 0 when the projected gradient is 0.
inline TangentPrediction MoveAlongProjectedGradient(const MultiplierEstimate& m,
                                                    double objective_scale,
                                                    double decrease) {
  TangentPrediction p;
  p.stationarity = m.stationarity;
  p.estimate_seconds = m.seconds;
  const double slope = ProjectedGradientSquaredNorm(m);  // -df/dalpha, f scaled
  if (!(slope > 0) || m.stationarity_residual.size() != m.column_refs.size()) return p;
  p.alpha = (decrease / objective_scale) / slope;
  for (size_t c = 0; c < m.column_refs.size(); ++c) {
    const MultiplierEstimate::Column& column = m.column_refs[c];
    const double moved =
        *column.value - p.alpha * m.stationarity_residual[c] * column.scale;
    const double clipped = std::min(std::max(moved, column.lower), column.upper);
    if (clipped != moved) ++p.clipped;
    *column.value = clipped;
  }
  return p;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_TANGENT_STEP_H_
