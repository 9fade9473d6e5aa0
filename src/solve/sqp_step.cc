#include "src/solve/sqp_step.h"

#include <Eigen/LU>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace ttc {
namespace {

// cbrt(eps) in units of each entry's scale, as IPOPT's exact Hessian
// (src/solve/ipopt_solver.cc).
constexpr double kHessianStep = 6e-6;

// The working set's KKT system [H + delta I, J_W'; J_W, -eps I] [x; lambda] = [-g; t_W]
// from one sparse LU per QP, by the Schur-complement method (Gill, Murray, Saunders &
// Wright, "A Schur-complement method for sparse quadratic programming", 1990): the LU is
// of K0, the system of a reference working set W0. A row added since is a bordering
// column (J_a' over the primal rows, -eps on the diagonal); a row of W0 dropped since is
// a unit column on its multiplier's row, which holds that multiplier at 0 and frees its
// equation. With Y = K0^-1 U and S = C - U'Y (dense, one row and column per change):
// w = S^-1 (r1 - U' K0^-1 r0), z = K0^-1 r0 - Y w. K0 is factorized again when the
// changes exceed `max_changes` or a row of W0 changes side. Why: the QP's iterations
// each refactorized their working set's KKT matrix, about 45% of an SQP run on HL-20
// (perf, docs/objective-step.md).
class SchurKkt {
 public:
  SchurKkt(const ActiveConstraints& rows, const std::vector<Eigen::Triplet<double>>& base,
           const std::vector<double>& gradient, double regularization, int max_changes)
      : rows_(rows),
        base_(base),
        gradient_(gradient),
        eps_(regularization),
        max_changes_(max_changes),
        n_(static_cast<int>(rows.columns.size())) {}

  // x, and the multipliers of the rows of `working` (those with side != 0, ascending).
  // `target(r)`: row r's right-hand side at its side. False: a singular system.
  template <typename Target>
  bool Solve(const std::vector<int>& side, const std::vector<int>& working,
             const Target& target, Eigen::VectorXd* x, Eigen::VectorXd* lambda) {
    std::vector<int> changes;
    bool refactor = !factorized_;
    if (!refactor) {
      for (int r = 0; r < rows_.rows && !refactor; ++r) {
        if ((side[r] != 0) != (reference_side_[r] != 0)) {
          changes.push_back(r);
        } else if (side[r] != reference_side_[r]) {
          refactor = true;  // a row of W0 on its other bound: another right-hand side
        }
      }
      if (static_cast<int>(changes.size()) > max_changes_) refactor = true;
    }
    if (refactor) {
      changes.clear();
      if (!Factorize(side, working, target)) return false;
    }
    const int k = static_cast<int>(changes.size());
    Eigen::VectorXd w;
    if (k > 0) {
      for (int r : changes)
        if (y_.find(r) == y_.end() && !ColumnSolve(r)) return false;
      Eigen::MatrixXd schur(k, k);
      Eigen::VectorXd rhs(k);
      for (int i = 0; i < k; ++i) {
        const int r = changes[i];
        const bool added = position_[r] < 0;
        for (int j = 0; j < k; ++j)
          schur(i, j) = (i == j && added ? -eps_ : 0.0) - BorderDot(r, y_[changes[j]]);
        rhs[i] = (added ? target(r) : 0.0) - BorderDot(r, v0_);
      }
      w = schur.fullPivLu().solve(rhs);
      if (!w.allFinite()) return false;
    }
    Eigen::VectorXd z = v0_;
    for (int i = 0; i < k; ++i) z -= w[i] * y_[changes[i]];
    if (!z.allFinite()) return false;
    *x = z.head(n_);
    lambda->resize(static_cast<int>(working.size()));
    for (size_t i = 0; i < working.size(); ++i) {
      const int r = working[i];
      if (position_[r] >= 0) {
        (*lambda)[i] = z[n_ + position_[r]];
      } else {
        const int at = static_cast<int>(std::find(changes.begin(), changes.end(), r) -
                                        changes.begin());
        (*lambda)[i] = w[at];
      }
    }
    return true;
  }
  int factorizations() const { return factorizations_; }

 private:
  template <typename Target>
  bool Factorize(const std::vector<int>& side, const std::vector<int>& working,
                 const Target& target) {
    factorized_ = false;
    y_.clear();
    reference_side_ = side;
    position_.assign(rows_.rows, -1);
    const int w = static_cast<int>(working.size());
    std::vector<Eigen::Triplet<double>> entries = base_;
    Eigen::VectorXd rhs(n_ + w);
    for (int c = 0; c < n_; ++c) rhs[c] = -gradient_[c];
    for (int i = 0; i < w; ++i) {
      const int r = working[i];
      position_[r] = i;
      for (int e = rows_.row_start[r]; e < rows_.row_start[r + 1]; ++e) {
        if (rows_.value[e] == 0.0) continue;
        entries.emplace_back(n_ + i, rows_.column[e], rows_.value[e]);
        entries.emplace_back(rows_.column[e], n_ + i, rows_.value[e]);
      }
      entries.emplace_back(n_ + i, n_ + i, -eps_);
      rhs[n_ + i] = target(r);
    }
    Eigen::SparseMatrix<double> kkt(n_ + w, n_ + w);
    kkt.setFromTriplets(entries.begin(), entries.end());
    kkt.makeCompressed();
    lu_.compute(kkt);
    ++factorizations_;
    if (lu_.info() != Eigen::Success) return false;
    v0_ = lu_.solve(rhs);
    if (lu_.info() != Eigen::Success || !v0_.allFinite()) return false;
    size_ = n_ + w;
    factorized_ = true;
    return true;
  }
  // K0^-1 u_r for a row changed since the factorization.
  bool ColumnSolve(int r) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(size_);
    if (position_[r] >= 0) {
      u[n_ + position_[r]] = 1;
    } else {
      for (int e = rows_.row_start[r]; e < rows_.row_start[r + 1]; ++e)
        u[rows_.column[e]] += rows_.value[e];
    }
    Eigen::VectorXd y = lu_.solve(u);
    if (lu_.info() != Eigen::Success || !y.allFinite()) return false;
    y_[r] = std::move(y);
    return true;
  }
  // u_r' v.
  double BorderDot(int r, const Eigen::VectorXd& v) const {
    if (position_[r] >= 0) return v[n_ + position_[r]];
    double sum = 0;
    for (int e = rows_.row_start[r]; e < rows_.row_start[r + 1]; ++e)
      sum += rows_.value[e] * v[rows_.column[e]];
    return sum;
  }

  const ActiveConstraints& rows_;
  const std::vector<Eigen::Triplet<double>>& base_;
  const std::vector<double>& gradient_;
  const double eps_;
  const int max_changes_;
  const int n_;
  bool factorized_ = false;
  int size_ = 0, factorizations_ = 0;
  std::vector<int> reference_side_, position_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
  Eigen::VectorXd v0_;
  std::unordered_map<int, Eigen::VectorXd> y_;
};

}  // namespace

Eigen::SparseMatrix<double> LagrangianHessian(const Transcription& probe,
                                              const ActiveConstraints& rows,
                                              const std::vector<double>& row_lambda) {
  if (static_cast<int>(row_lambda.size()) != rows.rows)
    throw std::invalid_argument("Lagrangian Hessian: multipliers do not match the rows");
  const int n = static_cast<int>(rows.columns.size());
  std::unordered_map<const double*, int> column_of;
  for (int c = 0; c < n; ++c) column_of[rows.columns[c].value] = c;
  ceres::Problem& p = *probe.problem;
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double*> parameters;
  std::vector<std::vector<double>> jacobians;
  std::vector<double*> jacobian_pointers;
  std::vector<double> residuals, plus, minus;
  int first_row = 0;
  for (const ResidualLabel& label : probe.residuals) {
    if (!IsConstraintKind(label.kind)) continue;
    const ceres::CostFunction* cost = p.GetCostFunctionForResidualBlock(label.id);
    const int num_rows = cost->num_residuals();
    const double* weights = row_lambda.data() + first_row;
    first_row += num_rows;
    if (label.kind == "bound") continue;  // linear
    if (std::all_of(weights, weights + num_rows, [](double w) { return w == 0.0; }))
      continue;
    p.GetParameterBlocksForResidualBlock(label.id, &parameters);
    // The block's free entries: (parameter block, component) and their column.
    std::vector<int> block_of, component_of, column;
    for (size_t k = 0; k < parameters.size(); ++k) {
      for (int i = 0; i < p.ParameterBlockSize(parameters[k]); ++i) {
        const auto it = column_of.find(parameters[k] + i);
        if (it == column_of.end()) continue;
        block_of.push_back(static_cast<int>(k));
        component_of.push_back(i);
        column.push_back(it->second);
      }
    }
    jacobians.resize(parameters.size());
    jacobian_pointers.resize(parameters.size());
    for (size_t k = 0; k < parameters.size(); ++k) {
      jacobians[k].resize(num_rows * p.ParameterBlockSize(parameters[k]));
      jacobian_pointers[k] = jacobians[k].data();
    }
    residuals.resize(num_rows);
    // lambda_b . J_b over the free entries, in own units.
    const auto weighted_gradient = [&](std::vector<double>* g) {
      if (!cost->Evaluate(parameters.data(), residuals.data(), jacobian_pointers.data()))
        throw std::runtime_error("Lagrangian Hessian: " + label.Name() +
                                 " could not be evaluated");
      g->assign(column.size(), 0.0);
      for (size_t e = 0; e < column.size(); ++e) {
        const int size = p.ParameterBlockSize(parameters[block_of[e]]);
        const double* jac = jacobians[block_of[e]].data();
        double sum = 0;
        for (int r = 0; r < num_rows; ++r)
          sum += weights[r] * jac[r * size + component_of[e]];
        (*g)[e] = sum;
      }
    };
    // Only this block's points change: the cache's entries would never hit again.
    if (probe.local_derivatives) probe.local_derivatives->Clear();
    for (size_t a = 0; a < column.size(); ++a) {
      double* entry = parameters[block_of[a]] + component_of[a];
      const double saved = *entry;
      const double scale_a = rows.columns[column[a]].scale;
      const double h = kHessianStep * scale_a;
      *entry = saved + h;
      weighted_gradient(&plus);
      *entry = saved - h;
      weighted_gradient(&minus);
      *entry = saved;
      for (size_t k = 0; k < column.size(); ++k) {
        const double value =
            (plus[k] - minus[k]) / (2 * h) * scale_a * rows.columns[column[k]].scale;
        if (value == 0.0) continue;
        entries.emplace_back(column[k], column[a], 0.5 * value);
        entries.emplace_back(column[a], column[k], 0.5 * value);
      }
    }
  }
  if (probe.local_derivatives) probe.local_derivatives->Clear();
  if (first_row != rows.rows)
    throw std::invalid_argument("Lagrangian Hessian: rows do not match the probe");
  Eigen::SparseMatrix<double> h(n, n);
  h.setFromTriplets(entries.begin(), entries.end());
  return h;
}

SqpStep SolveQpStep(const ActiveConstraints& rows,
                    const Eigen::SparseMatrix<double>& hessian,
                    const std::vector<double>& gradient,
                    const SqpStepSettings& settings) {
  const int n = static_cast<int>(rows.columns.size());
  const int m = rows.rows;
  if (hessian.rows() != n || hessian.cols() != n ||
      static_cast<int>(gradient.size()) != n)
    throw std::invalid_argument("QP step: sizes do not match");
  SqpStep out;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  // side: 2 equality, +1 held at upper, -1 held at lower, 0 free.
  std::vector<int> side(m, 0);
  for (int r = 0; r < m; ++r) {
    if (rows.active[r] == 2 || rows.lower[r] == rows.upper[r]) {
      side[r] = 2;
      continue;
    }
    const double to_upper = rows.upper[r] - rows.residual[r];
    const double to_lower = rows.residual[r] - rows.lower[r];
    if (to_upper <= settings.active_tolerance && to_upper <= to_lower) {
      side[r] = 1;
    } else if (to_lower <= settings.active_tolerance) {
      side[r] = -1;
    }
  }
  const auto row_times = [&](int r, const Eigen::VectorXd& v) {
    double sum = 0;
    for (int k = rows.row_start[r]; k < rows.row_start[r + 1]; ++k)
      sum += rows.value[k] * v[rows.column[k]];
    return sum;
  };
  const auto target = [&](int r) {
    return (side[r] == -1 ? rows.lower[r] : rows.upper[r]) - rows.residual[r];
  };
  std::vector<Eigen::Triplet<double>> base;
  for (int k = 0; k < hessian.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(hessian, k); it; ++it)
      base.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()),
                        it.value());
  for (int c = 0; c < n; ++c) base.emplace_back(c, c, settings.delta);
  Eigen::VectorXd lambda_w;
  std::vector<int> working;
  std::vector<bool> pinned(m, false);
  int last_dropped = -1;
  std::vector<int> drops(m, 0);
  SchurKkt kkt(rows, base, gradient, settings.regularization, settings.max_schur_changes);
  for (out.iterations = 0; out.iterations < settings.max_iterations; ++out.iterations) {
    working.clear();
    for (int r = 0; r < m; ++r)
      if (side[r] != 0) working.push_back(r);
    Eigen::VectorXd x;
    if (!kkt.Solve(side, working, target, &x, &lambda_w)) {
      out.stopped_by = "the KKT matrix could not be factorized";
      break;
    }
    const Eigen::VectorXd step = x - d;
    // Along the step from d: the first free inequality it crosses.
    double alpha = 1;
    int blocking = -1, blocking_side = 0;
    for (int r = 0; r < m; ++r) {
      if (side[r] != 0) continue;
      const double change = row_times(r, step);
      if (change == 0.0) continue;
      const double value = rows.residual[r] + row_times(r, d);
      const double limit = change > 0 ? (rows.upper[r] - value) / change
                                      : (rows.lower[r] - value) / change;
      if (limit < alpha) {
        alpha = std::max(limit, 0.0);
        blocking = r;
        blocking_side = change > 0 ? 1 : -1;
      }
    }
    d += alpha * step;
    // The row just dropped blocks at once: the working set is degenerate (its multiplier
    // is not unique; measured on HL-20, a gamma_rate row dropped and added 240 times).
    // It stays, and is not dropped again in this QP.
    if (blocking >= 0 && blocking == last_dropped && alpha <= 1e-10)
      pinned[blocking] = true;
    // A row dropped twice is held from then on (cycling through a degenerate set).
    if (blocking >= 0 && drops[blocking] >= 2) pinned[blocking] = true;
    last_dropped = -1;
    if (blocking >= 0) {
      side[blocking] = blocking_side;
      ++out.added;
      continue;
    }
    // At the working set's minimum: the inequality whose multiplier is most wrong-signed
    // (lambda >= 0 at an upper bound, <= 0 at a lower one) leaves it.
    // Multipliers at rounding level say nothing of their sign.
    const double noise =
        settings.sign_tolerance * std::max(1.0, lambda_w.lpNorm<Eigen::Infinity>());
    double worst = noise;
    int leaving = -1;
    for (int i = 0; i < static_cast<int>(working.size()); ++i) {
      const int r = working[i];
      if (pinned[r]) continue;
      const double wrong = side[r] == 1 ? -lambda_w[i] : side[r] == -1 ? lambda_w[i] : 0;
      if (wrong > worst) {
        worst = wrong;
        leaving = r;
      }
    }
    if (leaving < 0) {
      out.converged = true;
      break;
    }
    side[leaving] = 0;
    last_dropped = leaving;
    ++drops[leaving];
    ++out.dropped;
  }
  if (!out.converged && out.stopped_by.empty()) out.stopped_by = "iteration limit";
  out.factorizations = kkt.factorizations();
  out.d.assign(d.data(), d.data() + n);
  out.lambda.assign(m, 0.0);
  for (size_t i = 0; i < working.size() && static_cast<int>(i) < lambda_w.size(); ++i)
    out.lambda[working[i]] = lambda_w[i];
  out.working_rows = static_cast<int>(working.size());
  const Eigen::VectorXd hd = hessian * d;
  double gd = 0;
  for (int c = 0; c < n; ++c) gd += gradient[c] * d[c];
  out.model_change = gd + 0.5 * (d.dot(hd) + settings.delta * d.squaredNorm());
  return out;
}

}  // namespace ttc
