#include "src/solve/ipopt_solver.h"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace ttc {
namespace {

// IPOPT's default "infinite" bound magnitude (nlp_lower/upper_bound_inf).
constexpr double kIpoptInfinity = 1e19;

double Finite(double bound) {
  return std::clamp(bound, -2 * kIpoptInfinity, 2 * kIpoptInfinity);
}

// One residual block as IPOPT sees it: its first row, its parameter blocks, and for
// each block the NLP column of every ambient component (-1 when held constant).
struct BlockRows {
  ceres::CostFunction* cost = nullptr;
  std::vector<double*> parameters;
  std::vector<std::vector<int>> columns;
  int first_row = 0, num_rows = 0;
  int first_nonzero = 0;  // where this block's dense rows x free-columns start
  int num_free_columns = 0;
  // kExact: the free columns in Jacobian order (their layout entries and NLP columns),
  // and for each pair (a, b) of them the Hessian entry it adds to (row-major n x n).
  std::vector<double*> free_entry;
  std::vector<int> free_column;
  std::vector<int> hessian_entry;
};

class TranscriptionNlp : public Ipopt::TNLP {
 public:
  TranscriptionNlp(const Transcription& t, const ProblemSpec& spec,
                   VariableLayout* layout, const IpoptSettings& settings,
                   IpoptOutcome* outcome)
      : transcription_(t), settings_(settings), outcome_(outcome) {
    double* base = layout->state(0, 0);
    const std::vector<double> scales = ParameterScales(spec, *layout);
    // Columns: the free components of every parameter block, layout order.
    std::vector<int> column_of(layout->num_parameters(), -1);
    ceres::Problem& p = *t.problem;
    for (size_t b = 0; b < t.parameter_blocks.size(); ++b) {
      double* block = t.parameter_blocks[b];
      const int size = p.ParameterBlockSize(block);
      const std::vector<int>& constant = t.constant_components[b];
      if (p.IsParameterBlockConstant(block)) continue;
      for (int k = 0; k < size; ++k) {
        if (std::find(constant.begin(), constant.end(), k) != constant.end()) continue;
        const int flat = static_cast<int>(block + k - base);
        column_of[flat] = static_cast<int>(values_.size());
        values_.push_back(block + k);
        lower_.push_back(Finite(p.GetParameterLowerBound(block, k)));
        upper_.push_back(Finite(p.GetParameterUpperBound(block, k)));
        scale_.push_back(scales[flat]);
      }
    }
    const VariableLayout::StateLocation where = layout->LocateState(spec.objective_state);
    const int last = layout->grid(where.group).num_nodes() - 1;
    const int objective_flat =
        static_cast<int>(layout->state(where.group, last) + where.component - base);
    objective_column_ = column_of[objective_flat];
    if (objective_column_ < 0) {
      throw std::invalid_argument("SolveWithIpopt: the objective state is not free");
    }
    objective_scale_ = spec.state(spec.objective_state).scale;

    // Rows: every residual block, with its bounds.
    int row = 0, nonzero = 0;
    for (const ResidualLabel& label : t.residuals) {
      const std::vector<NamedQuantity>* quantities = nullptr;
      if (label.kind == "path") {
        quantities = &spec.path_constraints;
      } else if (label.kind == "terminal") {
        quantities = &spec.terminal_constraints;
      } else if (label.kind != "defect") {
        throw std::invalid_argument("SolveWithIpopt: residual block " + label.Name() +
                                    " has no place in the NLP (build the transcription "
                                    "with kCeresBounds and no objective bound)");
      }
      BlockRows r;
      r.cost =
          const_cast<ceres::CostFunction*>(p.GetCostFunctionForResidualBlock(label.id));
      p.GetParameterBlocksForResidualBlock(label.id, &r.parameters);
      for (double* block : r.parameters) {
        std::vector<int> cols(p.ParameterBlockSize(block));
        for (size_t k = 0; k < cols.size(); ++k) {
          cols[k] = column_of[static_cast<int>(block + k - base)];
          if (cols[k] >= 0) ++r.num_free_columns;
        }
        r.columns.push_back(std::move(cols));
      }
      r.first_row = row;
      r.num_rows = r.cost->num_residuals();
      r.first_nonzero = nonzero;
      for (int i = 0; i < r.num_rows; ++i) {
        if (quantities == nullptr) {
          row_lower_.push_back(0.0);
          row_upper_.push_back(0.0);
        } else {
          const NamedQuantity& q = (*quantities)[i];
          row_lower_.push_back(Finite(q.bounds.lower / q.scale));
          row_upper_.push_back(Finite(q.bounds.upper / q.scale));
        }
      }
      row += r.num_rows;
      nonzero += r.num_rows * r.num_free_columns;
      blocks_.push_back(std::move(r));
    }
    num_nonzeros_ = nonzero;
    if (settings_.hessian == IpoptHessian::kExact) BuildHessianStructure();
    outcome_->rows = row;
    outcome_->cols = static_cast<long>(values_.size());
    outcome_->jacobian_nonzeros = nonzero;
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(values_.size());
    m = static_cast<Ipopt::Index>(row_lower_.size());
    nnz_jac_g = num_nonzeros_;
    nnz_h_lag = static_cast<Ipopt::Index>(hessian_row_.size());  // 0: limited-memory
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u,
                       Ipopt::Index m, Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    std::copy(lower_.begin(), lower_.end(), x_l);
    std::copy(upper_.begin(), upper_.end(), x_u);
    std::copy(row_lower_.begin(), row_lower_.end(), g_l);
    std::copy(row_upper_.begin(), row_upper_.end(), g_u);
    return true;
  }

  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling,
                              Ipopt::Index n, Ipopt::Number* x_scaling,
                              bool& use_g_scaling, Ipopt::Index m,
                              Ipopt::Number* g_scaling) override {
    obj_scaling = 1.0;  // the objective below is divided by its scale already
    use_x_scaling = true;
    for (Ipopt::Index i = 0; i < n; ++i) x_scaling[i] = 1.0 / scale_[i];
    use_g_scaling = false;  // rows are scaled residuals
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m,
                          bool init_lambda, Ipopt::Number* lambda) override {
    const bool have_duals =
        static_cast<Ipopt::Index>(settings_.start_lambda.size()) == m &&
        static_cast<Ipopt::Index>(settings_.start_z_lower.size()) == n &&
        static_cast<Ipopt::Index>(settings_.start_z_upper.size()) == n;
    if ((init_z || init_lambda) && !have_duals) return false;  // no multipliers to offer
    for (Ipopt::Index i = 0; i < n; ++i) x[i] = *values_[i];
    if (init_z) {
      std::copy(settings_.start_z_lower.begin(), settings_.start_z_lower.end(), z_L);
      std::copy(settings_.start_z_upper.begin(), settings_.start_z_upper.end(), z_U);
    }
    if (init_lambda)
      std::copy(settings_.start_lambda.begin(), settings_.start_lambda.end(), lambda);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool,
              Ipopt::Number& obj_value) override {
    obj_value = x[objective_column_] / objective_scale_;
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number*, bool,
                   Ipopt::Number* grad_f) override {
    std::fill(grad_f, grad_f + n, 0.0);
    grad_f[objective_column_] = 1.0 / objective_scale_;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index,
              Ipopt::Number* g) override {
    SetPoint(x);
    for (const BlockRows& b : blocks_) {
      if (!b.cost->Evaluate(b.parameters.data(), g + b.first_row, nullptr)) return false;
    }
    return AllFinite(g, static_cast<int>(row_lower_.size()));
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* i_row, Ipopt::Index* j_col,
                  Ipopt::Number* values) override {
    if (values == nullptr) {  // the structure: dense rows x free columns per block
      for (const BlockRows& b : blocks_) {
        int e = b.first_nonzero;
        for (int r = 0; r < b.num_rows; ++r) {
          for (const std::vector<int>& cols : b.columns) {
            for (int c : cols) {
              if (c < 0) continue;
              i_row[e] = b.first_row + r;
              j_col[e] = c;
              ++e;
            }
          }
        }
      }
      return true;
    }
    SetPoint(x);
    ++outcome_->jacobian_evaluations;
    // Entries are keyed on exact inputs, so those of earlier points can never hit again;
    // Ceres clears the cache at each new point through its evaluation callback, which
    // direct Evaluate calls bypass.
    if (transcription_.local_derivatives) transcription_.local_derivatives->Clear();
    std::vector<double> residuals;
    std::vector<std::vector<double>> jacobians;
    std::vector<double*> jacobian_pointers;
    for (const BlockRows& b : blocks_) {
      residuals.resize(b.num_rows);
      jacobians.resize(b.parameters.size());
      jacobian_pointers.resize(b.parameters.size());
      for (size_t k = 0; k < b.parameters.size(); ++k) {
        jacobians[k].resize(b.num_rows * b.columns[k].size());
        jacobian_pointers[k] = jacobians[k].data();
      }
      if (!b.cost->Evaluate(b.parameters.data(), residuals.data(),
                            jacobian_pointers.data())) {
        return false;
      }
      int e = b.first_nonzero;
      for (int r = 0; r < b.num_rows; ++r) {
        for (size_t k = 0; k < b.parameters.size(); ++k) {
          const std::vector<int>& cols = b.columns[k];
          const double* row = jacobians[k].data() + r * cols.size();
          for (size_t c = 0; c < cols.size(); ++c) {
            if (cols[c] >= 0) values[e++] = row[c];
          }
        }
      }
    }
    return AllFinite(values, num_nonzeros_);
  }

  // sum_i lambda_i Hess(row_i); the objective is linear. Per block, column a of the
  // block's Hessian of lambda_b . r_b is (J(x + h e_a) - J(x - h e_a))^T lambda_b / 2h;
  // both halves of each off-diagonal pair are averaged into the lower triangle.
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* i_row,
              Ipopt::Index* j_col, Ipopt::Number* values) override {
    if (values == nullptr) {
      std::copy(hessian_row_.begin(), hessian_row_.end(), i_row);
      std::copy(hessian_col_.begin(), hessian_col_.end(), j_col);
      return true;
    }
    const auto start = std::chrono::steady_clock::now();
    SetPoint(x);
    ++outcome_->hessian_evaluations;
    std::fill(values, values + hessian_row_.size(), 0.0);
    std::vector<double> plus, minus;
    for (const BlockRows& b : blocks_) {
      const double* weights = lambda + b.first_row;
      if (std::all_of(weights, weights + b.num_rows, [](double w) { return w == 0.0; })) {
        continue;
      }
      // Only this block's points change below: its entries are the only ones worth
      // keeping, and entries of the other blocks' points would never hit.
      if (transcription_.local_derivatives) transcription_.local_derivatives->Clear();
      const int n = static_cast<int>(b.free_entry.size());
      for (int a = 0; a < n; ++a) {
        double* entry = b.free_entry[a];
        const double saved = *entry;
        const double h = kStep * scale_[b.free_column[a]];
        *entry = saved + h;
        if (!WeightedGradient(b, weights, &plus)) return false;
        *entry = saved - h;
        if (!WeightedGradient(b, weights, &minus)) return false;
        *entry = saved;
        for (int k = 0; k < n; ++k) {
          const double column = (plus[k] - minus[k]) / (2 * h);
          values[b.hessian_entry[k * n + a]] += (k == a ? 1.0 : 0.5) * column;
        }
      }
    }
    if (transcription_.local_derivatives) transcription_.local_derivatives->Clear();
    outcome_->hessian_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return AllFinite(values, static_cast<int>(hessian_row_.size()));
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    SetPoint(x);
    outcome_->objective = x[objective_column_];
    if (ip_data != nullptr) outcome_->iterations = ip_data->iter_count();
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    outcome_->iterations = iter;
    if (settings_.stop_requested && settings_.stop_requested()) {
      outcome_->interrupted = true;
      return false;
    }
    return true;
  }

 private:
  // cbrt(eps): balances the central difference's truncation (h^2) against rounding
  // (eps / h) in units of the column's scale.
  static constexpr double kStep = 6e-6;

  void BuildHessianStructure() {
    std::unordered_map<uint64_t, int> entry_of;  // (row, col), row >= col
    for (BlockRows& b : blocks_) {
      for (size_t k = 0; k < b.parameters.size(); ++k) {
        const std::vector<int>& cols = b.columns[k];
        for (size_t c = 0; c < cols.size(); ++c) {
          if (cols[c] < 0) continue;
          b.free_entry.push_back(b.parameters[k] + c);
          b.free_column.push_back(cols[c]);
        }
      }
      const int n = static_cast<int>(b.free_column.size());
      b.hessian_entry.resize(n * n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const int row = std::max(b.free_column[i], b.free_column[j]);
          const int col = std::min(b.free_column[i], b.free_column[j]);
          const uint64_t key = (static_cast<uint64_t>(row) << 32) | col;
          auto [it, inserted] =
              entry_of.emplace(key, static_cast<int>(hessian_row_.size()));
          if (inserted) {
            hessian_row_.push_back(row);
            hessian_col_.push_back(col);
          }
          b.hessian_entry[i * n + j] = it->second;
        }
      }
    }
    outcome_->hessian_nonzeros = static_cast<long>(hessian_row_.size());
  }

  // g = J_b^T weights over the block's free columns, at the point in the layout.
  bool WeightedGradient(const BlockRows& b, const double* weights,
                        std::vector<double>* g) {
    jacobian_buffers_.resize(b.parameters.size());
    jacobian_pointers_.resize(b.parameters.size());
    for (size_t k = 0; k < b.parameters.size(); ++k) {
      jacobian_buffers_[k].resize(b.num_rows * b.columns[k].size());
      jacobian_pointers_[k] = jacobian_buffers_[k].data();
    }
    residual_buffer_.resize(b.num_rows);
    if (!b.cost->Evaluate(b.parameters.data(), residual_buffer_.data(),
                          jacobian_pointers_.data())) {
      return false;
    }
    g->assign(b.free_entry.size(), 0.0);
    int a = 0;
    for (size_t k = 0; k < b.parameters.size(); ++k) {
      const std::vector<int>& cols = b.columns[k];
      for (size_t c = 0; c < cols.size(); ++c) {
        if (cols[c] < 0) continue;
        double sum = 0;
        for (int r = 0; r < b.num_rows; ++r) {
          sum += weights[r] * jacobian_buffers_[k][r * cols.size() + c];
        }
        (*g)[a++] = sum;
      }
    }
    return true;
  }

  void SetPoint(const Ipopt::Number* x) {
    for (size_t i = 0; i < values_.size(); ++i) *values_[i] = x[i];
  }
  static bool AllFinite(const double* v, int n) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(v[i])) return false;
    }
    return true;
  }

  const Transcription& transcription_;
  const IpoptSettings& settings_;
  IpoptOutcome* outcome_;
  std::vector<double*> values_;  // NLP column -> layout entry
  std::vector<double> lower_, upper_, scale_;
  std::vector<double> row_lower_, row_upper_;
  std::vector<BlockRows> blocks_;
  std::vector<Ipopt::Index> hessian_row_, hessian_col_;  // lower triangle (kExact)
  std::vector<std::vector<double>> jacobian_buffers_;
  std::vector<double*> jacobian_pointers_;
  std::vector<double> residual_buffer_;
  int num_nonzeros_ = 0;
  int objective_column_ = -1;
  double objective_scale_ = 1.0;
};

std::string StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    default:
      return "IPOPT status " + std::to_string(static_cast<int>(s));
  }
}

}  // namespace

IpoptOutcome SolveWithIpopt(const Transcription& t, const ProblemSpec& spec,
                            VariableLayout* layout, const IpoptSettings& settings) {
  IpoptOutcome outcome;
  const auto start = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<Ipopt::TNLP> nlp =
      new TranscriptionNlp(t, spec, layout, settings, &outcome);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *app->Options();
  o.SetIntegerValue("print_level", settings.print_level);
  o.SetStringValue("sb", "yes");  // no banner
  o.SetStringValue("hessian_approximation",
                   settings.hessian == IpoptHessian::kExact ? "exact" : "limited-memory");
  o.SetStringValue("linear_solver", "mumps");
  o.SetStringValue("nlp_scaling_method", "user-scaling");
  o.SetIntegerValue("max_iter", settings.max_iterations);
  if (!settings.output_file.empty()) {
    o.SetStringValue("output_file", settings.output_file);
    o.SetIntegerValue("file_print_level", 5);
  }
  if (settings.derivative_test) {
    o.SetStringValue("derivative_test", settings.hessian == IpoptHessian::kExact
                                            ? "second-order"
                                            : "first-order");
  }
  if (!settings.start_lambda.empty()) {
    o.SetStringValue("warm_start_init_point", "yes");  // IPOPT takes the duals given
    // Its warm-start pushes (default 1e-3) would move the point off its active bounds
    // and the multipliers off zero, undoing the start.
    for (const char* push :
         {"warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
          "warm_start_slack_bound_frac", "warm_start_mult_bound_push"})
      o.SetNumericValue(push, 1e-8);
  }
  o.SetNumericValue("tol", settings.tolerance);
  o.SetNumericValue("constr_viol_tol", settings.constraint_tolerance);
  // Bounds exactly as given: the default relaxation (1e-8 relative) would let a 1 km
  // altitude bound be missed by 1e-5 m, beyond the 1e-6 acceptance.
  o.SetNumericValue("bound_relax_factor", 0.0);
  if (settings.mu_target > 0) o.SetNumericValue("mu_target", settings.mu_target);
  if (settings.warm) {
    // Monotone: this IPOPT's adaptive barrier update raised mu from 1e-6 to ~0.4 in the
    // second iteration of a warm HL-20 start and walked away from the feasible point.
    o.SetStringValue("mu_strategy", "monotone");
    o.SetNumericValue("mu_init", settings.warm_mu_init);
    o.SetNumericValue("bound_push", 1e-8);
    o.SetNumericValue("bound_frac", 1e-8);
  }
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    throw std::runtime_error("IPOPT failed to initialize");
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  outcome.status = StatusName(status);
  outcome.succeeded =
      status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  outcome.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace ttc
