#include "src/solve/feasibility.h"

#include <cmath>
#include <cstdio>
#include <limits>

namespace ttc {
std::vector<double> EvaluateRows(const Transcription& t, const ResidualLabel& label) {
  std::vector<double> r(label.rows.size());
  const bool evaluated =
      t.problem->EvaluateResidualBlock(label.id, false, nullptr, r.data(), nullptr);
  for (double& value : r)
    if (!evaluated || !std::isfinite(value))
      value = std::numeric_limits<double>::infinity();
  return r;
}

FeasibilityReport CheckFeasibility(const Transcription& t) {
  FeasibilityReport report;
  for (const ResidualLabel& label : t.residuals) {
    const std::vector<double> r = EvaluateRows(t, label);
    if (label.kind == "smoothing") {
      for (double value : r) report.smoothing_cost += 0.5 * value * value;
      continue;
    }
    for (size_t k = 0; k < r.size(); ++k) {
      const double scaled = std::abs(r[k]);
      report.cost += 0.5 * r[k] * r[k];
      report.max_scaled_residual = std::max(report.max_scaled_residual, scaled);
      Worst* worst = nullptr;
      // Defects stay scaled; constraint violations go back to their own units.
      const double value = label.kind == "defect" ? scaled : scaled * label.row_scales[k];
      if (label.kind == "defect") worst = &report.defect;
      if (label.kind == "path") worst = &report.path;
      if (label.kind == "terminal") worst = &report.terminal;
      if (label.kind == "bound") worst = &report.bound;
      if (label.kind == "objective_bound") worst = &report.objective_bound;
      if (worst != nullptr && (value > worst->value || worst->where.empty())) {
        if (value > worst->value) worst->value = value;
        if (value >= worst->value) worst->where = label.Name() + ":" + label.rows[k];
      }
    }
  }
  return report;
}

std::string FeasibilityReport::WorstViolation(double defect_tolerance,
                                              double violation_tolerance) const {
  struct Kind {
    const char* name;
    const Worst* worst;
    double tolerance;
  };
  const Kind kinds[] = {{"defect", &defect, defect_tolerance},
                        {"path", &path, violation_tolerance},
                        {"terminal", &terminal, violation_tolerance},
                        {"bound", &bound, violation_tolerance},
                        {"objective bound", &objective_bound, violation_tolerance}};
  const Kind* worst = &kinds[0];
  for (const Kind& k : kinds)
    if (k.worst->value / k.tolerance > worst->worst->value / worst->tolerance) worst = &k;
  char value[32];
  std::snprintf(value, sizeof value, "%.3g", worst->worst->value);
  return std::string(worst->name) + " " + value + " at " + worst->worst->where;
}

FeasibleStopCallback::FeasibleStopCallback(const Transcription& t,
                                           double defect_tolerance,
                                           double violation_tolerance)
    : t_(t),
      defect_tolerance_(defect_tolerance),
      violation_tolerance_(violation_tolerance) {
  for (const ResidualLabel& label : t.residuals) {
    if (label.kind == "smoothing") continue;  // not a constraint: no tolerance
    for (double row_scale : label.row_scales) {
      const double tolerance =
          label.kind == "defect" ? defect_tolerance : violation_tolerance / row_scale;
      cost_threshold_ += 0.5 * tolerance * tolerance;
    }
  }
}

ceres::CallbackReturnType FeasibleStopCallback::operator()(
    const ceres::IterationSummary& summary) {
  // Checking every block costs about one residual evaluation: only near feasibility.
  // (With smoothing blocks switched on the solver's cost includes them, and this stops
  // only once their share is small too; a smoothing stage does not use this callback.)
  if (summary.cost > cost_threshold_) return ceres::SOLVER_CONTINUE;
  const FeasibilityReport r = CheckFeasibility(t_);
  return r.feasible_under_bound(defect_tolerance_, violation_tolerance_)
             ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
             : ceres::SOLVER_CONTINUE;
}

}  // namespace ttc
