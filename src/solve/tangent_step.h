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
#include <limits>

#include "src/check/multipliers.h"

namespace ttc {

struct TangentStepSettings {
  // Stop (certified) when the multipliers' stationarity (scaled, multipliers.h) at an
  // accepted point is at most this.
  double stationarity_tolerance = 1e-6;
  // A step aims at most at this fraction of the decrease of V(T) left to the optimum,
  // as estimated by EstimatedDecreaseLeft (aiming past the optimum costs a failed step).
  // Off (infinite) by default: with the Gauss-Newton corrections below, the cap held the
  // steps near 1e-4 m/s from 97.4 m/s on on HL-20's smoothed 6/24
  // (docs/objective-step.md).
  double gap_fraction = std::numeric_limits<double>::infinity();
  // Stop (bracketed) when a step of at most this, in units of the objective state's
  // scale, fails; the step halves on each failure.
  double min_step = 1e-5;
  // Factor on the step after an accepted one (halved after a failed one).
  double step_growth = 2;
  // After each prediction, up to this many Gauss-Newton corrections onto the active
  // constraints (CorrectOntoActiveConstraints, src/solve/smoothing_step.h), each tried
  // at up to `correction_backtracks` halvings, before the Levenberg-Marquardt corrector;
  // 0: none (the corrector alone, as before). Measured on HL-20 6/24 (smoothed model):
  // most corrected steps then need 0-1 LM iterations instead of 100-400.
  int corrections = 10;
  int correction_backtracks = 4;
  // A prediction still further than this from the constraints after its corrections
  // (ActiveViolation, scaled) fails at once, without the LM corrector. Infinite (the
  // default): always run LM. Measured on HL-20 6/24 (docs/objective-step.md): 1e-2
  // saves most of the LM iterations on the smoothed model (97.0125 m/s), but on the
  // exact model the corrections stall at the |x| kinks and every step then fails
  // (99.61 m/s after 150 steps), and through the model continuation it ends higher.
  double corrector_start_violation = std::numeric_limits<double>::infinity();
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
