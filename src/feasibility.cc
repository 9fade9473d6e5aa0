#include "src/feasibility.h"

#include <cmath>

namespace ttc {
FeasibilityReport CheckFeasibility(const Transcription& t) {
  FeasibilityReport report;
  for (const ResidualLabel& label : t.residuals) {
    std::vector<double> r(label.rows.size());
    t.problem->EvaluateResidualBlock(label.id, false, nullptr, r.data(), nullptr);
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

ceres::CallbackReturnType ResidualToleranceCallback::operator()(
    const ceres::IterationSummary& summary) {
  // 0.5 |r|^2 <= 0.5 tol^2 is necessary; only then is the max-norm worth computing.
  if (summary.cost > 0.5 * tolerance_ * tolerance_ * 1e3) return ceres::SOLVER_CONTINUE;
  for (const ResidualLabel& label : t_.residuals) {
    std::vector<double> r(label.rows.size());
    t_.problem->EvaluateResidualBlock(label.id, false, nullptr, r.data(), nullptr);
    for (double v : r) {
      if (std::abs(v) > tolerance_) return ceres::SOLVER_CONTINUE;
    }
  }
  return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
}

}  // namespace ttc
