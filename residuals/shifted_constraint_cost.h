// The augmented-Lagrangian form of a block of scaled constraint functions G (one residual
// block of a transcription built with TranscriptionOptions::constraint_functions), as a
// least-squares residual (Powell-Hestenes-Rockafellar, with rho = 1 on the scaled rows):
//   equality  G = target:   r = G - target + s
//   interval  L <= G <= U:  r = G - U + s+   if G - U + s+ > 0
//                           r = G - L - s-   if G - L - s- < 0
//                           r = 0            otherwise,   s+ = max(s, 0), s- = max(-s, 0)
// so that 0.5 r^2 = lambda^T c + 0.5 |c|^2 + const with the multiplier estimate s (upper
// side when positive, lower side when negative). The first-order update of the method is
// then s <- r at the subproblem's solution. `shifts` belongs to the caller and may change
// between solves.
#ifndef TTC_RESIDUALS_SHIFTED_CONSTRAINT_COST_H_
#define TTC_RESIDUALS_SHIFTED_CONSTRAINT_COST_H_

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ttc {

class ShiftedConstraintCost : public ceres::CostFunction {
 public:
  struct Row {
    bool equality = true;
    double lower = -std::numeric_limits<double>::infinity();  // or the equality's target
    double upper = std::numeric_limits<double>::infinity();
  };

  // `inner` (not owned) computes G; `shifts` points at num_residuals multipliers.
  ShiftedConstraintCost(const ceres::CostFunction* inner, std::vector<Row> rows,
                        const double* shifts)
      : inner_(inner), rows_(std::move(rows)), shifts_(shifts) {
    set_num_residuals(inner->num_residuals());
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
  }

  // The shifted residual of one row for the function value g and shift s, and its
  // derivative with respect to g (0 or 1).
  static double Shifted(const Row& row, double g, double s, double* derivative) {
    *derivative = 1.0;
    if (row.equality) return g - row.lower + s;
    const double above = g - row.upper + std::max(s, 0.0);
    if (above > 0) return above;
    const double below = g - row.lower - std::max(-s, 0.0);
    if (below < 0) return below;
    *derivative = 0.0;
    return 0.0;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!inner_->Evaluate(parameters, residuals, jacobians)) return false;
    const int m = num_residuals();
    for (int r = 0; r < m; ++r) {
      double derivative = 1.0;
      residuals[r] = Shifted(rows_[r], residuals[r], shifts_[r], &derivative);
      if (jacobians == nullptr || derivative == 1.0) continue;
      const std::vector<int32_t>& sizes = parameter_block_sizes();
      for (size_t b = 0; b < sizes.size(); ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) jacobians[b][r * sizes[b] + c] = 0.0;
      }
    }
    return true;
  }

 private:
  const ceres::CostFunction* inner_;
  std::vector<Row> rows_;
  const double* shifts_;
};

// sqrt(*weight) times an inner cost's residuals (the objective row of the subproblem).
class WeightedCost : public ceres::CostFunction {
 public:
  WeightedCost(const ceres::CostFunction* inner, const double* weight)
      : inner_(inner), weight_(weight) {
    set_num_residuals(inner->num_residuals());
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!inner_->Evaluate(parameters, residuals, jacobians)) return false;
    const double factor = std::sqrt(*weight_);
    const int m = num_residuals();
    for (int r = 0; r < m; ++r) residuals[r] *= factor;
    if (jacobians != nullptr) {
      const std::vector<int32_t>& sizes = parameter_block_sizes();
      for (size_t b = 0; b < sizes.size(); ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int k = 0; k < m * sizes[b]; ++k) jacobians[b][k] *= factor;
      }
    }
    return true;
  }

 private:
  const ceres::CostFunction* inner_;
  const double* weight_;
};

}  // namespace ttc

#endif  // TTC_RESIDUALS_SHIFTED_CONSTRAINT_COST_H_
