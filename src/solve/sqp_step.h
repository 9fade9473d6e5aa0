// A sequential quadratic programming step for the homotopy's finish (issue 15 item 2,
// docs/optimality-chain.md): at a feasible point, in the scaled variables y = x / s_x of
// src/check/multipliers.h, the inequality-constrained quadratic program
//   min_d  g.d + d.(H + delta I) d / 2
//   s.t.   equality rows:    J_r d = 0            (they hold at the point)
//          inequality rows:  lower_r <= c_r + J_r d <= upper_r
// with H the Hessian of the Lagrangian sum_i lambda_i c_i (the multipliers of an
// estimate at the point), solved by the primal active-set method (Nocedal & Wright,
// Algorithm 16.3) from d = 0 with the working set of the rows at their bounds: each
// iteration solves the equality-constrained QP of the working set (a sparse LU of one
// working set's KKT matrix, the changes since by its Schur complement), then either moves
// to the first inequality its step would cross (and adds it) or, at that QP's minimum,
// drops the inequality of the most wrong-signed multiplier; it stops when none is
// wrong-signed. delta > 0 makes the model convex (a trust region). Why: the tangent-space
// Newton step sees only the working set it starts with, and near HL-20's optimum dozens
// of nearly active rows (gamma_rate, the surfaces' bounds) are crossed by it, so its
// steps stay short and the working set changes at each one.
#ifndef TTC_SRC_SOLVE_SQP_STEP_H_
#define TTC_SRC_SOLVE_SQP_STEP_H_

#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "src/check/multipliers.h"
#include "src/transcription/transcription.h"

namespace ttc {

// sum_i lambda_i Hess c_i over the probe's constraint rows (row_lambda in their order, as
// MultiplierEstimate::row_lambda), in the scaled variables of `rows` (its columns):
// per residual block, central differences of lambda_b . J_b over each of its free
// entries (the bound rows are linear and skipped). Symmetric, both triangles. The point
// is restored.
Eigen::SparseMatrix<double> LagrangianHessian(const Transcription& probe,
                                              const ActiveConstraints& rows,
                                              const std::vector<double>& row_lambda);

struct SqpStepSettings {
  double delta = 1;  // the convexifying shift, scaled units
  int max_iterations = 500;
  // A row more than this inside its bounds at the point is inactive at d = 0; rows
  // within it (or past a bound) start in the working set, at the bound they are nearer.
  double active_tolerance = 1e-6;
  double regularization = 1e-10;  // -eps I in the KKT matrix's constraint block
  // A multiplier is wrong-signed beyond this times max(1, the largest |lambda|).
  double sign_tolerance = 1e-8;
  // Working-set changes carried by the Schur complement before the KKT matrix is
  // factorized again (src/solve/sqp_step.cc, SchurKkt).
  int max_schur_changes = 100;
};

struct SqpStep {
  std::vector<double> d;       // scaled, the columns of `rows`
  std::vector<double> lambda;  // per row, at the QP's solution (0 off the working set)
  double model_change = 0;     // g.d + d.(H + delta I) d / 2, scaled objective
  int iterations = 0, added = 0, dropped = 0;
  int working_rows = 0;    // at the end
  int factorizations = 0;  // sparse LUs of a KKT matrix
  bool converged = false;
  std::string stopped_by;  // why it did not converge ("" when it did)
};

// `gradient`: g, the scaled objective's gradient over the columns of `rows`.
SqpStep SolveQpStep(const ActiveConstraints& rows,
                    const Eigen::SparseMatrix<double>& hessian,
                    const std::vector<double>& gradient, const SqpStepSettings& settings);

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_SQP_STEP_H_
