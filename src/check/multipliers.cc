#include "src/check/multipliers.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SPQRSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "src/check/jacobian_structure.h"
#include "src/transcription/collocation_weights.h"

namespace ttc {

bool IsConstraintKind(const std::string& kind) {
  return kind == "defect" || kind == "path" || kind == "terminal" || kind == "bound";
}

namespace {

using QrMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

// Scaled bounds of one row: lower <= r <= upper.
struct RowBounds {
  double lower, upper;
};

// The scaled bounds of every row of every constraint block, in block order.
std::vector<std::vector<RowBounds>> RowBoundsOf(const Transcription& t,
                                                const ProblemSpec& spec,
                                                const VariableLayout& layout) {
  // Bound blocks come in AllBlocks order, one per block that is not wholly constant,
  // with a row per free component (transcription_impl.h).
  std::vector<std::vector<RowBounds>> bound_rows;
  for (const BlockRef& b : internal::AllBlocks(layout)) {
    const std::vector<int> constant = internal::ConstantComponents(spec, layout, b);
    const auto [bounds, scales, names] = internal::BlockBounds(spec, layout, b);
    if (constant.size() == bounds.size()) continue;
    std::vector<RowBounds> rows;
    for (int k = 0; k < static_cast<int>(bounds.size()); ++k) {
      if (std::find(constant.begin(), constant.end(), k) != constant.end()) continue;
      // BoundViolationCost(function_itself): r = (x - reference) / scale.
      const double reference = bounds[k].lower > -kUnbounded ? bounds[k].lower : 0.0;
      rows.push_back({(bounds[k].lower - reference) / scales[k],
                      (bounds[k].upper - reference) / scales[k]});
    }
    bound_rows.push_back(rows);
  }
  std::vector<std::vector<RowBounds>> out;
  size_t next_bound = 0;
  for (const ResidualLabel& label : t.residuals) {
    if (!IsConstraintKind(label.kind)) continue;
    std::vector<RowBounds> rows;
    if (label.kind == "defect") {
      rows.assign(label.rows.size(), {0.0, 0.0});
    } else if (label.kind == "bound") {
      if (next_bound >= bound_rows.size() ||
          bound_rows[next_bound].size() != label.rows.size())
        throw std::invalid_argument("bound blocks do not match the layout");
      rows = bound_rows[next_bound++];
    } else {
      const std::vector<NamedQuantity>& q =
          label.kind == "path" ? spec.path_constraints : spec.terminal_constraints;
      if (q.size() != label.rows.size())
        throw std::invalid_argument(label.Name() + " does not match the problem");
      for (const NamedQuantity& c : q)
        rows.push_back({c.bounds.lower / c.scale, c.bounds.upper / c.scale});
    }
    out.push_back(rows);
  }
  return out;
}

// min_lambda || g + A lambda ||_2 for the tall sparse A (n x m, `entries`) through the
// augmented system
//   [ I   A      ] [ r      ]   [ -g ]
//   [ A^T -delta I ] [ lambda ] = [  0 ],   r = -(g + A lambda),
// i.e. (A^T A + delta I) lambda = -A^T g, factorized once by CHOLMOD's simplicial LDL'
// (the matrix is quasi-definite, so every symmetric ordering has an LDL' factor). Why
// not QR of A: the free final time's row of A = J_A^T is dense (every defect depends
// on T), which makes A^T A, and so the QR's R, dense (minutes on a 51/205 mesh); here
// it is one dense row of the augmented matrix, which the fill-reducing ordering puts
// last. Two steps of iterative refinement against delta = 0 remove the regularization's
// bias where A has full column rank.
using AugmentedMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

}  // namespace

// The factorization of K = [I A; A^T -delta I], kept for more right-hand sides.
struct TangentProjector::Factor {
  int n = 0, m = 0;
  double delta = 0;
  AugmentedMatrix k;
  Eigen::CholmodSimplicialLDLT<AugmentedMatrix, Eigen::Lower> ldlt;

  // [r; lambda] for rhs [-g; 0], with two refinement steps against delta = 0.
  Eigen::VectorXd Solve(const Eigen::VectorXd& g) const {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
    rhs.head(n) = -g;
    Eigen::VectorXd x = ldlt.solve(rhs);
    for (int pass = 0; pass < 2; ++pass) {
      // The residual against delta = 0: K_0 x = K x + delta [0; lambda].
      Eigen::VectorXd kx = k.selfadjointView<Eigen::Lower>() * x;
      kx.tail(m) += delta * x.tail(m);
      x += ldlt.solve(Eigen::VectorXd(rhs - kx));
    }
    return x;
  }
};

std::vector<double> TangentProjector::Project(const std::vector<double>& v) const {
  if (static_cast<int>(v.size()) != factor_->n)
    throw std::invalid_argument("tangent projection: the vector has the wrong size");
  const Eigen::VectorXd x =
      factor_->Solve(Eigen::Map<const Eigen::VectorXd>(v.data(), factor_->n));
  std::vector<double> out(factor_->n);
  for (int i = 0; i < factor_->n; ++i) out[i] = -x[i];  // r = -(v + A mu)
  return out;
}

namespace {

std::shared_ptr<TangentProjector::Factor> FactorAugmented(
    int n, int m, const std::vector<Eigen::Triplet<double, SuiteSparse_long>>& entries,
    double delta) {
  auto f = std::make_shared<TangentProjector::Factor>();
  f->n = n;
  f->m = m;
  f->delta = delta;
  std::vector<Eigen::Triplet<double, int>> lower;  // lower triangle of K
  lower.reserve(entries.size() + n + m);
  for (int i = 0; i < n; ++i) lower.emplace_back(i, i, 1.0);
  for (int j = 0; j < m; ++j) lower.emplace_back(n + j, n + j, -delta);
  for (const auto& e : entries)  // A(row, col) sits at K(n + col, row)
    lower.emplace_back(n + static_cast<int>(e.col()), static_cast<int>(e.row()),
                       e.value());
  f->k.resize(n + m, n + m);
  f->k.setFromTriplets(lower.begin(), lower.end());
  f->ldlt.compute(f->k);
  if (f->ldlt.info() != Eigen::Success)
    throw std::runtime_error("multipliers: CHOLMOD LDL' of the augmented system failed");
  return f;
}

// The free columns of the probe's variable blocks, in order: where each value lives,
// its scale and bounds, and which is the objective state's final value.
struct ProbeColumns {
  std::vector<double> scale;
  std::vector<MultiplierEstimate::Column> refs;
  int objective_column = -1;
};
ProbeColumns ColumnsOf(const Transcription& t, const ProblemSpec& spec,
                       const VariableLayout& layout) {
  ProbeColumns out;
  const double* base = layout.state(0, 0);
  const std::vector<double> parameter_scales = ParameterScales(spec, layout);
  const auto [objective_group, objective_component] =
      layout.LocateState(spec.objective_state);
  const double* objective_block =
      layout.state(objective_group, layout.grid(objective_group).num_nodes() - 1);
  const std::vector<BlockRef> layout_blocks = internal::AllBlocks(layout);
  if (layout_blocks.size() != t.parameter_blocks.size())
    throw std::invalid_argument("multipliers: parameter blocks do not match the layout");
  for (size_t b = 0; b < t.parameter_blocks.size(); ++b) {
    double* block = t.parameter_blocks[b];
    if (t.problem->IsParameterBlockConstant(block)) continue;
    const std::vector<int>& constant = t.constant_components[b];
    const int size = t.problem->ParameterBlockSize(block);
    const std::vector<ScalarBounds> bounds =
        internal::BlockBounds(spec, layout, layout_blocks[b]).bounds;
    for (int k = 0; k < size; ++k) {
      if (std::find(constant.begin(), constant.end(), k) != constant.end()) continue;
      if (block == objective_block && k == objective_component)
        out.objective_column = static_cast<int>(out.scale.size());
      out.scale.push_back(parameter_scales[(block - base) + k]);
      out.refs.push_back({block + k, out.scale.back(), bounds[k].lower, bounds[k].upper});
    }
  }
  return out;
}

// out += (J diag(scale))^T lambda: the constraints' part of the Lagrangian's gradient
// in the scaled variables.
void AddScaledTransposeTimes(const ceres::CRSMatrix& jacobian,
                             const std::vector<double>& scale,
                             const std::vector<double>& lambda, double* out) {
  for (int r = 0; r < jacobian.num_rows; ++r) {
    if (lambda[r] == 0.0) continue;
    for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k)
      out[jacobian.cols[k]] += lambda[r] * jacobian.values[k] * scale[jacobian.cols[k]];
  }
}

// The constraint rows' values and Jacobian (in Ceres' units) at the point.
void EvaluateConstraintRows(const Transcription& t, std::vector<double>* residuals,
                            ceres::CRSMatrix* jacobian) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = VariableBlocks(t);
  for (const ResidualLabel& l : t.residuals)
    if (IsConstraintKind(l.kind)) evaluate.residual_blocks.push_back(l.id);
  if (!t.problem->Evaluate(evaluate, nullptr, residuals, nullptr, jacobian))
    throw std::runtime_error("multipliers: the Jacobian could not be evaluated");
}

}  // namespace

namespace {

// The estimate at options.active_tolerance alone.
MultiplierEstimate EstimateAtTolerance(const Transcription& t, const ProblemSpec& spec,
                                       const VariableLayout& layout,
                                       const MultiplierOptions& options) {
  if (spec.objective_state < 0)
    throw std::invalid_argument("multipliers: the problem has no objective");
  const std::vector<double*> variable_blocks = VariableBlocks(t);
  for (double* b : variable_blocks) {
    for (int k = 0; k < t.problem->ParameterBlockSize(b); ++k) {
      // Ceres reports an unset bound as -+DBL_MAX.
      constexpr double kNone = std::numeric_limits<double>::max();
      if (t.problem->GetParameterLowerBound(b, k) > -kNone ||
          t.problem->GetParameterUpperBound(b, k) < kNone)
        throw std::invalid_argument(
            "multipliers: the transcription has Ceres bounds; build it with "
            "kHingeResiduals so that bounds are rows");
    }
  }

  // Columns: free components of the variable blocks, in order; their scales.
  MultiplierEstimate m;
  ProbeColumns probe_columns = ColumnsOf(t, spec, layout);
  const std::vector<double>& column_scale = probe_columns.scale;
  const int objective_column = probe_columns.objective_column;
  m.column_refs = probe_columns.refs;
  m.objective_column = objective_column;
  const int num_columns = static_cast<int>(column_scale.size());
  const double objective_scale = spec.state(spec.objective_state).scale;
  // grad_y f: d(x_obj / s_obj) / d(x / s_x) = s_x / s_obj at the objective's column.
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(num_columns);
  if (objective_column >= 0)
    gradient[objective_column] = column_scale[objective_column] / objective_scale;

  // Rows and the Jacobian at the point.
  for (const ResidualLabel& l : t.residuals) {
    if (!IsConstraintKind(l.kind)) continue;
    BlockMultipliers b;
    b.kind = l.kind;
    b.group = l.group;
    b.index = l.index;
    b.rows = l.rows;
    b.lambda.assign(l.rows.size(), 0.0);
    b.active.assign(l.rows.size(), 0);
    m.blocks.push_back(std::move(b));
  }
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  EvaluateConstraintRows(t, &residuals, &jacobian);
  if (jacobian.num_cols != num_columns)
    throw std::invalid_argument("multipliers: Jacobian columns do not match the layout");
  m.rows = jacobian.num_rows;
  m.columns = num_columns;
  const std::vector<std::vector<RowBounds>> bounds = RowBoundsOf(t, spec, layout);

  // Active set, flat over rows: +-1 inequality at upper/lower, 2 equality, 0 inactive.
  std::vector<int> active(m.rows, 0);
  std::vector<double> slack(m.rows, 0.0);  // distance to the bound of `active`
  {
    int row = 0;
    for (const std::vector<RowBounds>& block : bounds) {
      for (const RowBounds& b : block) {
        const double r = residuals[row];
        if (b.lower == b.upper) {
          active[row] = 2;
        } else {
          const double to_lower = r - b.lower, to_upper = b.upper - r;
          if (to_upper <= options.active_tolerance && to_upper <= to_lower) {
            active[row] = 1;
            slack[row] = to_upper;
          } else if (to_lower <= options.active_tolerance) {
            active[row] = -1;
            slack[row] = to_lower;
          }
        }
        ++row;
      }
    }
  }

  // Scaled Jacobian rows: J_y = J_x diag(s_x).
  std::vector<double> lambda(m.rows, 0.0);
  for (m.passes = 0; m.passes < options.max_passes;) {
    std::vector<int> rows;  // the active rows, in order
    for (int r = 0; r < m.rows; ++r)
      if (active[r] != 0) rows.push_back(r);
    std::vector<Eigen::Triplet<double, SuiteSparse_long>> entries;
    for (int a = 0; a < static_cast<int>(rows.size()); ++a) {
      const int r = rows[a];
      for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k) {
        const double v = jacobian.values[k] * column_scale[jacobian.cols[k]];
        if (v != 0.0) entries.emplace_back(jacobian.cols[k], a, v);
      }
    }
    std::fill(lambda.begin(), lambda.end(), 0.0);
    ++m.passes;
    m.active_rows = static_cast<int>(rows.size());
    if (rows.empty()) break;
    Eigen::VectorXd solution;
    if (options.solver == MultiplierSolver::kSparseQr) {
      QrMatrix a(num_columns, static_cast<SuiteSparse_long>(rows.size()));
      a.setFromTriplets(entries.begin(), entries.end());
      a.makeCompressed();
      Eigen::SPQR<QrMatrix> qr;
      qr.compute(a);
      if (qr.info() != Eigen::Success)
        throw std::runtime_error("multipliers: SuiteSparseQR failed");
      m.rank = static_cast<int>(qr.rank());
      solution = qr.solve(Eigen::VectorXd(-gradient));
    } else {
      const std::shared_ptr<TangentProjector::Factor> factor = FactorAugmented(
          num_columns, static_cast<int>(rows.size()), entries, options.regularization);
      solution = factor->Solve(gradient).tail(factor->m);
      m.tangent_space = std::make_shared<TangentProjector>(factor);
      m.rank = -1;
    }
    int dropped = 0;
    for (int a = 0; a < static_cast<int>(rows.size()); ++a) {
      const int r = rows[a];
      double l = solution[a];
      if (options.drop_wrong_sign &&
          ((active[r] == 1 && l < 0) || (active[r] == -1 && l > 0))) {
        if (std::abs(l) > options.sign_tolerance) {
          active[r] = 0;
          ++dropped;
        }
        l = 0.0;
      }
      lambda[r] = l;
    }
    m.dropped_wrong_sign += dropped;
    if (dropped == 0) break;
  }

  // Stationarity over every column, complementarity over every inequality row.
  Eigen::VectorXd stationarity = gradient;
  AddScaledTransposeTimes(jacobian, column_scale, lambda, stationarity.data());
  m.objective_gradient_norm = gradient.lpNorm<Eigen::Infinity>();
  const double denominator = std::max(1.0, m.objective_gradient_norm);
  double unscaled = 0, unscaled_gradient = 0;
  for (int c = 0; c < num_columns; ++c) {
    const double v = std::abs(stationarity[c]) / denominator;
    if (v > m.stationarity || m.stationarity_where.empty()) {
      m.stationarity = std::max(m.stationarity, v);
      if (v >= m.stationarity && c < static_cast<int>(t.parameter_names.size()))
        m.stationarity_where = t.parameter_names[c];
    }
    // In Ceres' units: d/dx = (d/dy) / s_x, objective times s_obj.
    unscaled =
        std::max(unscaled, std::abs(stationarity[c]) * objective_scale / column_scale[c]);
    unscaled_gradient = std::max(
        unscaled_gradient, std::abs(gradient[c]) * objective_scale / column_scale[c]);
  }
  m.stationarity_unscaled = unscaled / std::max(1.0, unscaled_gradient);
  m.stationarity_residual.assign(stationarity.data(),
                                 stationarity.data() + stationarity.size());
  m.row_lambda = lambda;
  int row = 0;
  for (BlockMultipliers& b : m.blocks) {
    for (size_t k = 0; k < b.rows.size(); ++k, ++row) {
      b.lambda[k] = lambda[row];
      b.active[k] = active[row];
      if (active[row] == 1 || active[row] == -1) {
        ++m.active_inequalities;
        m.complementarity =
            std::max(m.complementarity, std::abs(lambda[row] * slack[row]));
      }
    }
  }
  m.method =
      std::string("least squares min ||grad f + J_A^T lambda||_2 by ") +
      (options.solver == MultiplierSolver::kSparseQr
           ? "SuiteSparseQR of J_A^T"
           : "CHOLMOD LDL' of the augmented system [I J_A^T; J_A -delta I] with two "
             "refinement steps") +
      " on the scaled NLP "
      "(variables / ParameterScales, objective / its state's scale); active: equalities "
      "and inequalities within the active tolerance of a bound; wrong-signed active "
      "inequalities dropped and the least squares solved again";
  m.active_tolerance = options.active_tolerance;
  return m;
}

}  // namespace

MultiplierOptions CertificateMultiplierOptions() {
  MultiplierOptions o;
  o.active_tolerance = 1e-6;
  o.max_active_tolerance = 1e-3;
  return o;
}

MultiplierEstimate EstimateMultipliers(const Transcription& t, const ProblemSpec& spec,
                                       const VariableLayout& layout,
                                       const MultiplierOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!(options.active_tolerance > 0))
    throw std::invalid_argument("multipliers: the active tolerance must be positive");
  MultiplierEstimate best = EstimateAtTolerance(t, spec, layout, options);
  std::vector<std::pair<double, double>> tried = {
      {options.active_tolerance, best.first_order_error()}};
  MultiplierOptions larger = options;
  // 10^(log10(first) + k), not first * 10^k: 1e-6 * 10 is 9.999...e-06 in doubles.
  const double first_exponent = std::log10(options.active_tolerance);
  for (int k = 1; (larger.active_tolerance = std::pow(10.0, first_exponent + k)) <=
                  options.max_active_tolerance * (1 + 1e-9);
       ++k) {
    MultiplierEstimate e = EstimateAtTolerance(t, spec, layout, larger);
    tried.emplace_back(larger.active_tolerance, e.first_order_error());
    if (e.first_order_error() < best.first_order_error()) best = std::move(e);
  }
  if (tried.size() > 1)
    best.method +=
        "; the active tolerance of the smallest max(stationarity, complementarity) of "
        "those tried";
  best.tolerances_tried = std::move(tried);
  best.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

std::vector<double> LagrangianGradientAt(const Transcription& probe,
                                         const ProblemSpec& spec,
                                         const MultiplierEstimate& estimate) {
  std::vector<double> scale;
  for (const MultiplierEstimate::Column& c : estimate.column_refs)
    scale.push_back(c.scale);
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  EvaluateConstraintRows(probe, &residuals, &jacobian);
  if (static_cast<int>(estimate.row_lambda.size()) != jacobian.num_rows ||
      jacobian.num_cols != static_cast<int>(scale.size()))
    throw std::invalid_argument("Lagrangian gradient: multipliers do not match the rows");
  std::vector<double> gradient(scale.size(), 0.0);
  const int objective = estimate.objective_column;
  if (objective >= 0)
    gradient[objective] = scale[objective] / spec.state(spec.objective_state).scale;
  AddScaledTransposeTimes(jacobian, scale, estimate.row_lambda, gradient.data());
  return gradient;
}

ActiveConstraints ActiveConstraintsAt(const Transcription& t, const ProblemSpec& spec,
                                      const VariableLayout& layout,
                                      double active_tolerance, bool with_jacobian) {
  const std::vector<double*> variable_blocks = VariableBlocks(t);
  const double* base = layout.state(0, 0);
  const std::vector<double> parameter_scales = ParameterScales(spec, layout);
  const std::vector<BlockRef> layout_blocks = internal::AllBlocks(layout);
  if (layout_blocks.size() != t.parameter_blocks.size())
    throw std::invalid_argument("active constraints: blocks do not match the layout");
  const double* objective_block = nullptr;
  int objective_component = -1;
  if (spec.objective_state >= 0) {
    const auto location = layout.LocateState(spec.objective_state);
    objective_block =
        layout.state(location.group, layout.grid(location.group).num_nodes() - 1);
    objective_component = location.component;
  }
  ActiveConstraints a;
  for (size_t b = 0; b < t.parameter_blocks.size(); ++b) {
    double* block = t.parameter_blocks[b];
    if (t.problem->IsParameterBlockConstant(block)) continue;
    const std::vector<int>& constant = t.constant_components[b];
    const std::vector<ScalarBounds> bounds =
        internal::BlockBounds(spec, layout, layout_blocks[b]).bounds;
    for (int k = 0; k < t.problem->ParameterBlockSize(block); ++k) {
      if (std::find(constant.begin(), constant.end(), k) != constant.end()) continue;
      if (block == objective_block && k == objective_component)
        a.objective_column = static_cast<int>(a.columns.size());
      a.columns.push_back({block + k, parameter_scales[(block - base) + k],
                           bounds[k].lower, bounds[k].upper});
    }
  }
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = variable_blocks;
  for (const ResidualLabel& l : t.residuals)
    if (IsConstraintKind(l.kind)) evaluate.residual_blocks.push_back(l.id);
  std::vector<double> residuals;
  if (with_jacobian) {
    ceres::CRSMatrix jacobian;
    if (!t.problem->Evaluate(evaluate, nullptr, &residuals, nullptr, &jacobian))
      throw std::runtime_error("active constraints: the Jacobian could not be evaluated");
    if (jacobian.num_cols != static_cast<int>(a.columns.size()))
      throw std::invalid_argument("active constraints: columns do not match the layout");
    a.row_start = jacobian.rows;
    a.column = jacobian.cols;
    a.value.resize(jacobian.values.size());
    for (size_t k = 0; k < jacobian.values.size(); ++k)
      a.value[k] = jacobian.values[k] * a.columns[jacobian.cols[k]].scale;
  } else if (!t.problem->Evaluate(evaluate, nullptr, &residuals, nullptr, nullptr)) {
    throw std::runtime_error("active constraints: the rows could not be evaluated");
  }
  a.rows = static_cast<int>(residuals.size());
  a.residual = residuals;
  int row = 0;
  for (const std::vector<RowBounds>& block : RowBoundsOf(t, spec, layout)) {
    for (const RowBounds& b : block) {
      const double r = residuals[row];
      int active = 0;
      if (b.lower == b.upper) {
        active = 2;
      } else {
        const double to_lower = r - b.lower, to_upper = b.upper - r;
        if (to_upper <= active_tolerance && to_upper <= to_lower) {
          active = 1;
        } else if (to_lower <= active_tolerance) {
          active = -1;
        }
      }
      a.lower.push_back(b.lower);
      a.upper.push_back(b.upper);
      a.active.push_back(active);
      ++row;
    }
  }
  for (const ResidualLabel& l : t.residuals) {
    if (!IsConstraintKind(l.kind)) continue;
    for (const std::string& r : l.rows) a.names.push_back(l.Name() + ":" + r);
  }
  if (static_cast<int>(a.names.size()) != a.rows || row != a.rows)
    throw std::invalid_argument("active constraints: rows do not match the labels");
  return a;
}

std::vector<GroupCostates> CostatesFromMultipliers(const MultiplierEstimate& m,
                                                   const ProblemSpec& spec,
                                                   const VariableLayout& layout) {
  const double T = *layout.final_time();
  const double T_ref = spec.final_time.scale;
  const double objective_scale =
      spec.objective_state >= 0 ? spec.state(spec.objective_state).scale : 1.0;
  std::vector<GroupCostates> out;
  for (int g = 0; g < layout.num_groups(); ++g) {
    GroupCostates c;
    c.group = spec.groups[g].name;
    for (const NamedQuantity& q : spec.groups[g].states) c.states.push_back(q.name);
    const int n = static_cast<int>(c.states.size());
    const std::vector<double>& tau = layout.grid(g).node_tau;
    for (int i = 0; i < layout.grid(g).segments; ++i) {
      const BlockMultipliers* block = nullptr;
      for (const BlockMultipliers& b : m.blocks) {
        if (b.kind == "defect" && b.group == c.group && b.index == i) block = &b;
      }
      if (block == nullptr || static_cast<int>(block->lambda.size()) != 2 * n)
        throw std::invalid_argument("costates: no defect multipliers of " + c.group +
                                    " segment " + std::to_string(i));
      const double t0 = tau[2 * i] * T, h = (tau[2 * i + 2] - tau[2 * i]) * T;
      // Rows a and b one by one are not costates (measured: they straddle it by O(h),
      // with opposite signs); their sum is the segment's Gauss-Lobatto quadrature of
      // f - xdot, whose multiplier is the segment's mean costate (multipliers.h).
      c.t.push_back(t0 + 0.5 * h);
      std::vector<double> p(n);
      for (int s = 0; s < n; ++s) {
        const double row_scale = spec.groups[g].states[s].scale / T_ref;
        p[s] = objective_scale * 0.5 * (block->lambda[s] + block->lambda[n + s]) /
               (row_scale * h);
      }
      c.p.push_back(p);
    }
    out.push_back(std::move(c));
  }
  return out;
}

nlohmann::json MultipliersSectionJson(const MultiplierEstimate& m,
                                      const std::vector<GroupCostates>& costates) {
  nlohmann::json j;
  j["convention"] =
      "L = x_obj(T) / scale_obj + sum lambda_i r_i over the scaled constraint rows r_i "
      "(residual labels); lambda >= 0 at an upper bound, <= 0 at a lower bound, 0 off "
      "its bounds; active: 2 equality, 1 upper, -1 lower, 0 inactive";
  nlohmann::json defects = nlohmann::json::object();
  nlohmann::json others = nlohmann::json::array();
  for (const BlockMultipliers& b : m.blocks) {
    if (b.kind == "defect") {
      defects[b.group].push_back(b.lambda);
    } else {
      others.push_back({{"kind", b.kind},
                        {"group", b.group},
                        {"index", b.index},
                        {"rows", b.rows},
                        {"lambda", b.lambda},
                        {"active", b.active}});
    }
  }
  j["defects"] = defects;  // per group, per segment: rows in label order (x@a..., x@b...)
  j["constraints"] = others;
  nlohmann::json c = nlohmann::json::object();
  for (const GroupCostates& g : costates) {
    c[g.group] = {{"states", g.states}, {"t", g.t}, {"p", g.p}};
  }
  j["costates"] = c;
  j["costate_convention"] =
      "p_k(t_c) = scale_obj lambda / (row_scale h) at the collocation points (H = p . f, "
      "p(T) = d x_obj(T) / d x(T)); src/check/multipliers.h";
  return j;
}

nlohmann::json OptimalitySectionJson(const MultiplierEstimate& m,
                                     const MultiplierOptions& options) {
  return {{"stationarity", m.stationarity},
          {"stationarity_where", m.stationarity_where},
          {"stationarity_unscaled", m.stationarity_unscaled},
          {"complementarity", m.complementarity},
          {"scaling",
           "variables / ParameterScales, objective / its state's scale; stationarity = "
           "||grad f + J^T lambda||_inf / max(1, ||grad f||_inf)"},
          {"active_rows", m.active_rows},
          {"active_inequalities", m.active_inequalities},
          {"dropped_wrong_sign", m.dropped_wrong_sign},
          {"active_tolerance", m.active_tolerance},
          {"active_tolerances_tried",
           [&m] {
             nlohmann::json tried = nlohmann::json::array();
             for (const auto& [tolerance, error] : m.tolerances_tried)
               tried.push_back(
                   {{"active_tolerance", tolerance}, {"first_order_error", error}});
             return tried;
           }()},
          {"rank", m.rank},  // -1: not computed (the augmented solve)
          {"regularization",
           options.solver == MultiplierSolver::kSparseQr ? 0.0 : options.regularization},
          {"rows", m.rows},
          {"columns", m.columns},
          {"passes", m.passes},
          {"wall_time_s", m.seconds},
          {"method", m.method}};
}

IpoptDuals IpoptDualStart(const MultiplierEstimate& m, const ProblemSpec& spec,
                          const VariableLayout& layout) {
  std::vector<double> scales;  // free columns, layout order
  const std::vector<double> all = ParameterScales(spec, layout);
  int flat = 0;
  for (const BlockRef& b : internal::AllBlocks(layout)) {
    const std::vector<int> constant = internal::ConstantComponents(spec, layout, b);
    const int size = internal::BlockSize(layout, b);
    for (int k = 0; k < size; ++k, ++flat) {
      if (std::find(constant.begin(), constant.end(), k) == constant.end())
        scales.push_back(all[flat]);
    }
  }
  IpoptDuals d;
  std::vector<double> bound_lambda;
  for (const BlockMultipliers& b : m.blocks) {
    std::vector<double>& into = b.kind == "bound" ? bound_lambda : d.lambda;
    into.insert(into.end(), b.lambda.begin(), b.lambda.end());
  }
  if (bound_lambda.size() != scales.size())
    throw std::invalid_argument("IpoptDualStart: bound rows do not match the columns");
  for (size_t c = 0; c < scales.size(); ++c) {
    d.z_lower.push_back(bound_lambda[c] < 0 ? -bound_lambda[c] / scales[c] : 0.0);
    d.z_upper.push_back(bound_lambda[c] > 0 ? bound_lambda[c] / scales[c] : 0.0);
  }
  return d;
}

double WarmStartBarrier(const MultiplierEstimate& m, double tolerance,
                        double uncertified_mu, double certified) {
  if (!(m.first_order_error() <= certified)) return uncertified_mu;
  return std::min(tolerance / 10, uncertified_mu);
}

std::string DescribeOptimality(const MultiplierEstimate& m) {
  char buffer[600];
  std::snprintf(buffer, sizeof buffer,
                "first order: stationarity %.3e (scaled; %.3e unscaled) at %s, "
                "complementarity %.3e; %d active rows (%d inequalities, %d dropped for "
                "their sign) within %.0e of a bound, %d passes, %.1f s",
                m.stationarity, m.stationarity_unscaled, m.stationarity_where.c_str(),
                m.complementarity, m.active_rows, m.active_inequalities,
                m.dropped_wrong_sign, m.active_tolerance, m.passes, m.seconds);
  std::string text = buffer;
  if (m.rank >= 0) text += ", rank " + std::to_string(m.rank);
  return text;
}

}  // namespace ttc
