// A boundary condition held softly: one component of a parameter block pulled toward its
// fixed value, for the minimal-violation solve of the infeasibility diagnosis
// (src/solve/infeasibility.h). With x the component, v its fixed value and s its scale,
//   r = weight (x - v) / s,
// linear in x, so the Jacobian is the constant weight / s in column `component`.
#ifndef TTC_RESIDUALS_FIXED_VALUE_COST_H_
#define TTC_RESIDUALS_FIXED_VALUE_COST_H_

#include <ceres/ceres.h>

#include <algorithm>

namespace ttc {

class FixedValueCost : public ceres::CostFunction {
 public:
  FixedValueCost(int block_size, int component, double value, double scale, double weight)
      : block_size_(block_size),
        component_(component),
        value_(value),
        factor_(weight / scale) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(block_size);
  }

  static ceres::CostFunction* Create(int block_size, int component, double value,
                                     double scale, double weight) {
    return new FixedValueCost(block_size, component, value, scale, weight);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = factor_ * (parameters[0][component_] - value_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + block_size_, 0.0);
      jacobians[0][component_] = factor_;
    }
    return true;
  }

 private:
  int block_size_, component_;
  double value_, factor_;
};

}  // namespace ttc

#endif  // TTC_RESIDUALS_FIXED_VALUE_COST_H_
