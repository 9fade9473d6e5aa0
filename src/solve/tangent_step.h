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
#include <deque>
#include <limits>
#include <vector>

#include "src/check/multipliers.h"

namespace ttc {

struct TangentStepSettings {
  // Stop (certified) when the multipliers' stationarity (scaled, multipliers.h) at an
  // accepted point is at most this.
  double stationarity_tolerance = 1e-6;
  // Also stop (certified) when the certificate, the estimate again with active
  // tolerances 10, 100, ... times `multipliers.active_tolerance` up to this
  // (MultiplierOptions::max_active_tolerance), has a first-order error max(stationarity,
  // complementarity) of at most stationarity_tolerance; tried at the first accepted
  // point and, once a step has failed, at each accepted point. 0: the step's estimate
  // alone. Why: a warm start from an interior-point optimum (IPOPT's) has its active
  // rows up to ~1e-3 inside their bounds, where the step's 1e-6 sees a first-order error
  // of 6e-4 (HL-20 smoothed 6/24, docs/optimality.md) and brackets instead.
  double certificate_max_active_tolerance = 1e-3;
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
  // The Levenberg-Marquardt corrector's iteration limit after a prediction (0: the
  // homotopy's step_iterations). Why lower: on HL-20 6/24 most corrected predictions
  // need 0-1 iterations and a step that fails spends the whole limit (50 failed steps
  // took 14,339 of 18,120 iterations through the model continuation with 400).
  int corrector_iterations = 0;
  // Pairs of the limited-memory BFGS model of the reduced Hessian (ReducedLbfgs); 0:
  // the projected gradient alone (steepest descent on the tangent space).
  int quasi_newton_memory = 0;
  // Truncated Newton steps on the tangent space (ProjectedSteihaugCg) with at most this
  // many Hessian products each (0: off). The Hessian of the Lagrangian along a
  // direction is a forward difference of LagrangianGradientAt (one Jacobian a product).
  int newton_cg_iterations = 0;
  double newton_initial_radius = 0.3;  // trust region, scaled variables, 2-norm
  double newton_cg_tolerance = 0.1;    // relative projected residual to stop CG
  // After the predictor stops uncertified (bracketed or at its step limit): up to this
  // many SQP steps (src/solve/sqp_step.h; 0: none). Each solves the inequality QP of
  // the Lagrangian's Hessian (plus delta I) and the linearized rows, moves by its step,
  // then makes the Gauss-Newton corrections onto the constraints with V(T) held at the
  // model's prediction (released if they do not reach them), with no
  // Levenberg-Marquardt corrector; a step is kept when feasible and lower (delta then
  // follows the trust-region rule on the ratio of the decrease to the model's), else
  // delta grows tenfold. Stops on the certificate. Why: near the optimum the
  // predictor's LM corrector meets each lowered V(T) bound by giving up the least
  // weighted active row, so it brackets uncertified, and its tangent-space steps do not
  // see the dozens of nearly active rows they cross (docs/optimality-chain.md).
  int finish_steps = 0;
  double finish_initial_delta = 1;  // scaled units
  double finish_min_delta = 1e-8;
  // The SQP steps stop (uncertified) after this many tries in a row that were not kept
  // (a QP that did not converge, a step not feasible or not lower). Why: on HL-20's exact
  // model the steps stall at the |x| kinks; measured on 6/24, 274 of 300 tries after
  // the last kept one were not kept (docs/objective-step.md).
  int finish_max_rejections = 20;
  // Gauss-Newton corrections (V(T) free) that project a start feasible on a nearby model
  // onto this one (HomotopySettings::first_stage_bound finite).
  int projection_corrections = 20;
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

inline double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += a[i] * b[i];
  return sum;
}

// A limited-memory BFGS model (Nocedal & Wright, Algorithm 7.4) of the Hessian of the
// Lagrangian on the tangent space, from the accepted points: their scaled values y_k
// and projected gradients r_k = g + J_A^T lambda_k (MultiplierEstimate's stationarity
// residuals). Pairs s = y_{k+1} - y_k, q = r_{k+1} - r_k are kept when s.q > 0 (the
// curvature condition), the oldest dropped beyond `memory`. Why: the projected
// gradient alone is steepest descent, and its steps cannot tell how far V(T) can fall
// along them before the constraints' curvature stops it (the corrector then creeps or
// the step fails); the model gives the step, and its predicted decrease, both.
class ReducedLbfgs {
 public:
  explicit ReducedLbfgs(int memory) : memory_(memory) {}

  // At an accepted point. A point of another size starts a new model.
  void Accept(const std::vector<double>& y, const std::vector<double>& r) {
    if (y.size() != r.size()) return;
    if (!last_y_.empty() && last_y_.size() == y.size() && memory_ > 0) {
      std::vector<double> s(y.size()), q(y.size());
      double sq = 0, ss = 0, qq = 0;
      for (size_t i = 0; i < y.size(); ++i) {
        s[i] = y[i] - last_y_[i];
        q[i] = r[i] - last_r_[i];
        sq += s[i] * q[i];
        ss += s[i] * s[i];
        qq += q[i] * q[i];
      }
      if (sq > 1e-10 * std::sqrt(ss * qq) && sq > 0) {
        s_.push_back(std::move(s));
        q_.push_back(std::move(q));
        rho_.push_back(1 / sq);
        if (static_cast<int>(s_.size()) > memory_) {
          s_.pop_front();
          q_.pop_front();
          rho_.pop_front();
        }
      } else {
        ++skipped_;
      }
    } else if (last_y_.size() != y.size()) {
      s_.clear();
      q_.clear();
      rho_.clear();
    }
    last_y_ = y;
    last_r_ = r;
  }

  // H r by the two-loop recursion, H_0 = (s.q / q.q) I of the newest pair; r itself
  // without pairs.
  std::vector<double> Apply(const std::vector<double>& r) const {
    std::vector<double> v = r;
    const int m = static_cast<int>(s_.size());
    std::vector<double> a(m);
    for (int k = m - 1; k >= 0; --k) {
      a[k] = rho_[k] * Dot(s_[k], v);
      for (size_t i = 0; i < v.size(); ++i) v[i] -= a[k] * q_[k][i];
    }
    if (m > 0) {
      const double gamma = 1 / (rho_[m - 1] * Dot(q_[m - 1], q_[m - 1]));
      for (double& x : v) x *= gamma;
    }
    for (int k = 0; k < m; ++k) {
      const double b = rho_[k] * Dot(q_[k], v);
      for (size_t i = 0; i < v.size(); ++i) v[i] += (a[k] - b) * s_[k][i];
    }
    return v;
  }

  int pairs() const { return static_cast<int>(s_.size()); }
  int skipped() const { return skipped_; }

 private:
  int memory_;
  std::deque<std::vector<double>> s_, q_;
  std::deque<double> rho_;
  std::vector<double> last_y_, last_r_;
  int skipped_ = 0;
};

// The estimate's free columns in scaled units, y = x / s_x.
inline std::vector<double> ScaledColumnValues(const MultiplierEstimate& m) {
  std::vector<double> y(m.column_refs.size());
  for (size_t c = 0; c < y.size(); ++c)
    y[c] = *m.column_refs[c].value / m.column_refs[c].scale;
  return y;
}

// Moves every free column of the estimate but the objective's by d (scaled, clipped to
// its bounds) and the objective's by `objective_change` (own units): to the V(T) a
// model predicts on the feasible set. Returns the components clipped.
inline int MoveAlongStep(const MultiplierEstimate& m, const std::vector<double>& d,
                         double objective_change) {
  int clipped = 0;
  for (size_t c = 0; c < m.column_refs.size() && c < d.size(); ++c) {
    const MultiplierEstimate::Column& column = m.column_refs[c];
    const double moved = static_cast<int>(c) == m.objective_column
                             ? *column.value + objective_change
                             : *column.value + d[c] * column.scale;
    const double bounded = std::min(std::max(moved, column.lower), column.upper);
    if (bounded != moved) ++clipped;
    *column.value = bounded;
  }
  return clipped;
}

// The quasi-Newton step d = -alpha H r on the model f - alpha q + alpha^2 q / 2,
// q = r.H r: its decrease D(alpha) = q (alpha - alpha^2 / 2) is at most q / 2 (the full
// step, alpha = 1); alpha is the smallest with D(alpha) = `decrease`, or 1. Moves by
// MoveAlongStep with the objective's column lowered by D(alpha): the V(T) the model
// predicts on the feasible set, so that the corrections need not lift it (to first
// order they hold it). Returns what it did, with alpha = 0 (nothing moved) when the
// model is not positive along r.
struct QuasiNewtonMove {
  TangentPrediction prediction;
  double decrease = 0;  // D(alpha), own units
};
inline QuasiNewtonMove MoveAlongQuasiNewton(const MultiplierEstimate& m,
                                            const std::vector<double>& hr,
                                            double objective_scale, double decrease) {
  QuasiNewtonMove out;
  out.prediction.stationarity = m.stationarity;
  out.prediction.estimate_seconds = m.seconds;
  if (hr.size() != m.stationarity_residual.size() || m.column_refs.size() != hr.size())
    return out;
  const double q = Dot(m.stationarity_residual, hr);
  if (!(q > 0)) return out;
  const double wanted = decrease / objective_scale;  // scaled
  const double alpha = wanted >= 0.5 * q ? 1.0 : 1 - std::sqrt(1 - 2 * wanted / q);
  out.prediction.alpha = alpha;
  out.decrease = q * (alpha - 0.5 * alpha * alpha) * objective_scale;
  std::vector<double> d(hr.size());
  for (size_t c = 0; c < hr.size(); ++c) d[c] = -alpha * hr[c];
  out.prediction.clipped = MoveAlongStep(m, d, -out.decrease);
  return out;
}

// One truncated Newton step on the tangent space: projected conjugate gradients
// (Gould, Hribar & Nocedal 2001) with Steihaug's trust region on
//   min_d  m(d) = r.d + d.H d / 2   s.t.  J_A d = 0,  |d|_2 <= radius,
// r the projected gradient (stationarity residual), H the Hessian of the Lagrangian
// applied by `hessian_times`, the projection on the tangent space by `project`. Stops on
// the boundary, on negative curvature (to the boundary along it), when the projected
// residual falls below `tolerance` of its start, or after `max_iterations` products.
struct TruncatedNewtonStep {
  std::vector<double> d;
  double model_change = 0;          // m(d), scaled objective; <= 0
  double slope = 0, curvature = 0;  // r.d and d.H d: m(a d) = a slope + a^2 curvature / 2
  int products = 0;                 // Hessian products
  bool on_boundary = false, negative_curvature = false;
};
template <class HessianTimes, class Project>
TruncatedNewtonStep ProjectedSteihaugCg(const std::vector<double>& r,
                                        const HessianTimes& hessian_times,
                                        const Project& project, double radius,
                                        int max_iterations, double tolerance) {
  using Vector = std::vector<double>;
  const size_t n = r.size();
  TruncatedNewtonStep out;
  if (n == 0) return out;
  Vector g = project(r);
  if (g.size() != n) return out;
  Vector d(n, 0.0), hd(n, 0.0), residual = r, p(n);
  for (size_t i = 0; i < n; ++i) p[i] = -g[i];
  double rg = Dot(residual, g);
  const double stop = tolerance * std::sqrt(std::max(rg, 0.0));
  // The step to the boundary along p from d: tau >= 0 with |d + tau p| = radius.
  const auto to_boundary = [&](const Vector& dir) {
    const double dd = Dot(d, d), dp = Dot(d, dir), pp = Dot(dir, dir);
    return (-dp + std::sqrt(dp * dp + pp * std::max(radius * radius - dd, 0.0))) / pp;
  };
  for (int k = 0; k < max_iterations && rg > 0; ++k) {
    const Vector hp = hessian_times(p);
    ++out.products;
    const double curvature = Dot(p, hp);
    double alpha = curvature > 0 ? rg / curvature : 0;
    bool last = false;
    if (curvature <= 0) {
      out.negative_curvature = true;
      alpha = to_boundary(p);
      last = true;
    } else {
      Vector trial(n);
      for (size_t i = 0; i < n; ++i) trial[i] = d[i] + alpha * p[i];
      if (std::sqrt(Dot(trial, trial)) >= radius) {
        alpha = to_boundary(p);
        out.on_boundary = true;
        last = true;
      }
    }
    for (size_t i = 0; i < n; ++i) {
      d[i] += alpha * p[i];
      hd[i] += alpha * hp[i];
      residual[i] += alpha * hp[i];
    }
    if (last) break;
    const Vector g_next = project(residual);
    const double rg_next = Dot(residual, g_next);
    if (std::sqrt(std::max(rg_next, 0.0)) <= stop) break;
    const double beta = rg_next / rg;
    for (size_t i = 0; i < n; ++i) p[i] = -g_next[i] + beta * p[i];
    g = g_next;
    rg = rg_next;
  }
  out.slope = Dot(r, d);
  out.curvature = Dot(d, hd);
  out.model_change = out.slope + 0.5 * out.curvature;
  out.d = std::move(d);
  return out;
}

// The truncated Newton step at the point the probe's parameter blocks hold, where
// `estimate` was taken (with the multipliers' drop_wrong_sign off: the step stays on the
// whole active set): ProjectedSteihaugCg on the estimate's tangent space, each Hessian
// product a forward difference of LagrangianGradientAt with the estimate's
// multipliers held. The point is restored before return.
inline TruncatedNewtonStep TruncatedNewtonStepAt(const Transcription& probe,
                                                 const ProblemSpec& spec,
                                                 const MultiplierEstimate& estimate,
                                                 double radius, int max_products,
                                                 double tolerance) {
  if (!estimate.tangent_space) return {};
  const std::vector<MultiplierEstimate::Column>& columns = estimate.column_refs;
  std::vector<double> saved(columns.size());
  for (size_t c = 0; c < columns.size(); ++c) saved[c] = *columns[c].value;
  const std::vector<double> at_point = LagrangianGradientAt(probe, spec, estimate);
  const auto hessian_times = [&](const std::vector<double>& v) {
    const double h = 1e-6 / std::max(std::sqrt(Dot(v, v)), 1e-300);
    for (size_t c = 0; c < columns.size(); ++c)
      *columns[c].value = saved[c] + h * v[c] * columns[c].scale;
    std::vector<double> hv = LagrangianGradientAt(probe, spec, estimate);
    for (size_t c = 0; c < columns.size(); ++c) *columns[c].value = saved[c];
    for (size_t c = 0; c < hv.size(); ++c) hv[c] = (hv[c] - at_point[c]) / h;
    return hv;
  };
  const auto project = [&](const std::vector<double>& v) {
    return estimate.tangent_space->Project(v);
  };
  return ProjectedSteihaugCg(estimate.stationarity_residual, hessian_times, project,
                             radius, max_products, tolerance);
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_TANGENT_STEP_H_
