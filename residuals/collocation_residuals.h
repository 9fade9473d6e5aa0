// Ceres cost functions of the multi-rate Gauss-Lobatto transcription.
//
// Scaling: every residual is divided by the characteristic size the problem declares
// for its quantity (ProblemSpec::scale): a defect of state x_k by x_k's scale, a path or
// terminal constraint violation by that constraint's scale. The solver then sees
// residuals of order one, so one tolerance (max scaled defect) means the same thing for
// altitude in metres and latitude in radians. Parameters are not rescaled: Ceres'
// Jacobi scaling of the normal equations does that job for the trust region.
//
// Each cost function depends on a variable list of parameter blocks (nodes of several
// grids, control points, T), found by running the same arithmetic in double once
// (TrajectoryEvaluator). Its Jacobian comes from the same arithmetic recorded on a tape
// (TapeCollocationCost: the pointwise functions' local Jacobians and the constant
// weights of the linear interpolation and defect formulas, swept in reverse), or, for
// comparison, from a DynamicAutoDiffCostFunction with a fixed stride
// (CollocationJacobian::kAutoDiff).
#ifndef TTC_RESIDUALS_COLLOCATION_RESIDUALS_H_
#define TTC_RESIDUALS_COLLOCATION_RESIDUALS_H_

#include <ceres/ceres.h>

#include <type_traits>
#include <utility>
#include <vector>

#include "residuals/block_table.h"
#include "src/transcription/collocation_weights.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/problem_spec.h"
#include "src/transcription/trajectory_evaluator.h"

namespace ttc {

// Derivatives per autodiff pass; a block of N parameters takes ceil(N / kJetStride).
constexpr int kJetStride = 104;

// Violation of lower <= g <= upper: g - lower below, g - upper above, zero inside. A g
// that is not a number is neither inside nor outside: it is returned, so that the
// residual says so instead of reading as satisfied.
template <typename T>
T Hinge(const T& g, const ScalarBounds& b) {
  if (g < T(b.lower)) return g - b.lower;
  if (g > T(b.upper)) return g - b.upper;
  if (g <= T(b.upper)) return T(0.0);
  return g;
}

// The constraint residual: its violation, or (for sparsity probes) the function itself,
// so that the structure of inactive constraints shows too.
template <typename T>
T ConstraintResidual(const T& g, const NamedQuantity& q, bool function_itself) {
  return (function_itself ? g : Hinge(g, q.bounds)) / q.scale;
}

// --- What each residual computes, on any evaluator --------------------------------

// Defects of eqs. (9)-(10) on segment i of group g, 2 x (group size) residuals:
//   C_c = sum_j w_x[j] x_j + h (sum_j w_f[j] f_j + 98/360 f_c),  c = a, b;  h = segment
//   i's length (T / n_g on equal segments)
// (collocation_weights.h). The residual is C_c / h times T_ref / scale_x: a rate error
// made dimensionless with the state's scale and the problem's characteristic time
// T_ref (the final time's scale). Dividing by h matters: C_c itself shrinks with h, and
// a least-squares solver would then lower a free final time to shrink the defects
// instead of satisfying them. inverse_scale[k] = T_ref / scale_k.
template <typename T, class Problem>
void ComputeDefects(TrajectoryEvaluator<T, Problem>& ev, const CrossGridMap& map, int g,
                    int i, const std::vector<double>& inverse_scale, T* residuals) {
  const int first = ev.first_state(g), n = ev.group_size(g);
  const T h = ev.FinalTime() / map.grid(g).WidthInverse(i);
  const T* x[3];
  const T* f[3];
  for (int j = 0; j < 3; ++j) {
    const int lattice = map.LatticeOfNode(g, 2 * i + j);
    x[j] = ev.GroupStateAtLattice(g, lattice);
    f[j] = ev.RatesAtLattice(lattice) + first;
  }
  const DefectWeights* weights[2] = {&kDefectA, &kDefectB};
  for (int c = 0; c < 2; ++c) {
    const DefectWeights& w = *weights[c];
    const T* fc = ev.RatesAtCollocation(g, 2 * i + c) + first;
    for (int s = 0; s < n; ++s) {
      T rate_sum = w.collocation_rate * fc[s];
      T state_sum = T(0.0);
      for (int j = 0; j < 3; ++j) {
        state_sum += w.state[j] * x[j][s];
        rate_sum += w.node_rate[j] * f[j][s];
      }
      residuals[c * n + s] = (state_sum / h + rate_sum) * inverse_scale[first + s];
    }
  }
}

// A path point of the finest grid: a lattice point (kind node) or a collocation point.
struct PathPoint {
  bool at_node;
  int index;  // lattice point, or collocation point of the finest group
};

template <typename T, class Problem>
void ComputePathViolations(TrajectoryEvaluator<T, Problem>& ev, const Problem& problem,
                           const CrossGridMap& map, const PathPoint& point, T* residuals,
                           bool function_itself = false) {
  const auto& spec = problem.spec();
  const int fine = map.num_groups() - 1;
  const T* x = point.at_node ? ev.StateAtLattice(point.index)
                             : ev.StateAtCollocation(fine, point.index);
  const T* u = point.at_node ? ev.ControlAtLattice(point.index)
                             : ev.ControlAtCollocation(fine, point.index);
  const double tau =
      point.at_node ? map.LatticeTau(point.index) : map.CollocationTau(fine, point.index);
  const int ns = spec.num_states(), nu = static_cast<int>(spec.controls.size());
  std::vector<T> in(x, x + ns);
  in.insert(in.end(), u, u + nu);
  in.push_back(tau * ev.FinalTime());
  std::vector<T> g(spec.path_constraints.size());
  CachedLocalChainRule(
      ev.cache(), LocalDerivativeCache::kPathConstraints,
      [&problem, ns, nu](const auto* v, auto* out) {
        problem.PathConstraints(v, v + ns, v[ns + nu], out);
      },
      in.data(), static_cast<int>(in.size()), g.data(), static_cast<int>(g.size()),
      DifferentiatedLocalInputs<Problem>(ns, nu));
  for (size_t k = 0; k < g.size(); ++k) {
    residuals[k] = ConstraintResidual(g[k], spec.path_constraints[k], function_itself);
  }
}

template <typename T, class Problem>
void ComputeTerminalViolations(TrajectoryEvaluator<T, Problem>& ev,
                               const Problem& problem, const CrossGridMap& map,
                               T* residuals, bool function_itself = false) {
  const auto& spec = problem.spec();
  const T* x = ev.StateAtLattice(map.num_lattice_points() - 1);
  std::vector<T> g(spec.terminal_constraints.size());
  if constexpr (std::is_same_v<T, TapeScalar>) {
    // The terminal functions are generic code, run on local Jets and chained.
    LocalChainRule(
        [&problem](const auto* v, auto* out) { problem.TerminalConstraints(v, out); }, x,
        spec.num_states(), g.data(), static_cast<int>(g.size()));
  } else {
    problem.TerminalConstraints(x, g.data());
  }
  for (size_t k = 0; k < g.size(); ++k) {
    residuals[k] =
        ConstraintResidual(g[k], spec.terminal_constraints[k], function_itself);
  }
}

// --- The Ceres side: one functor holding which blocks it reads -------------------

// Compute(ev, residuals) is one of the three computations above, bound to its indices.
template <class Problem, class Computation>
class CollocationFunctor {
 public:
  CollocationFunctor(const Problem& problem, const CrossGridMap& map, BlockTable table,
                     Computation compute, LocalDerivativeCache* cache)
      : problem_(problem),
        map_(map),
        table_(std::move(table)),
        compute_(compute),
        cache_(cache) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    TrajectoryEvaluator<T, Problem> ev(
        problem_, map_, [&](const BlockRef& b) { return parameters[table_.Position(b)]; },
        cache_);
    compute_(ev, residuals);
    return true;
  }

 private:
  const Problem& problem_;
  const CrossGridMap& map_;
  BlockTable table_;
  Computation compute_;
  LocalDerivativeCache* cache_;
};

// The same computation as an analytic cost function: residuals in double as the autodiff
// one's; for the Jacobian, one pass on TapeScalars (the block's parameters, flattened in
// table order, are the tape's first nodes) and one reverse sweep.
template <class Problem, class Computation>
class TapeCollocationCost : public ceres::CostFunction {
 public:
  TapeCollocationCost(const Problem& problem, const CrossGridMap& map, BlockTable table,
                      Computation compute, LocalDerivativeCache* cache,
                      const std::vector<int>& block_sizes, int num_residuals)
      : problem_(problem),
        map_(map),
        table_(std::move(table)),
        compute_(compute),
        cache_(cache) {
    set_num_residuals(num_residuals);
    int offset = 0;
    for (size_t p = 0; p < block_sizes.size(); ++p) {
      mutable_parameter_block_sizes()->push_back(block_sizes[p]);
      offset_.push_back(offset);
      for (int k = 0; k < block_sizes[p]; ++k) block_of_.push_back(static_cast<int>(p));
      offset += block_sizes[p];
    }
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (jacobians == nullptr) {
      TrajectoryEvaluator<double, Problem> ev(
          problem_, map_,
          [&](const BlockRef& b) { return parameters[table_.Position(b)]; }, cache_);
      compute_(ev, residuals);
      return true;
    }
    const int num_parameters = static_cast<int>(block_of_.size());
    Tape& tape = Tape::ThisThread();
    tape.Reset();
    // The parameters are the tape's first nodes, 0 .. num_parameters - 1.
    std::vector<TapeScalar> seeds(num_parameters);
    for (int i = 0; i < num_parameters; ++i) {
      const int p = block_of_[i];
      seeds[i] = TapeScalar::Variable(parameters[p][i - offset_[p]]);
    }
    TrajectoryEvaluator<TapeScalar, Problem> ev(
        problem_, map_,
        [&](const BlockRef& b) { return seeds.data() + offset_[table_.Position(b)]; },
        cache_);
    const int rows = num_residuals();
    std::vector<TapeScalar> r(rows);
    compute_(ev, r.data());
    std::vector<int> outputs(rows);
    for (int row = 0; row < rows; ++row) {
      residuals[row] = r[row].a;
      outputs[row] = r[row].node;
    }
    thread_local std::vector<double> adjoint;
    tape.Sweep(outputs, &adjoint);
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    for (int i = 0; i < num_parameters; ++i) {
      const int p = block_of_[i];
      if (jacobians[p] == nullptr) continue;
      const int k = i - offset_[p];
      for (int row = 0; row < rows; ++row)
        jacobians[p][row * sizes[p] + k] = adjoint[static_cast<size_t>(i) * rows + row];
    }
    return true;
  }

 private:
  const Problem& problem_;
  const CrossGridMap& map_;
  BlockTable table_;
  Computation compute_;
  LocalDerivativeCache* cache_;
  std::vector<int> offset_;    // per parameter block: its first flat parameter
  std::vector<int> block_of_;  // per flat parameter: its block
};

// How a collocation cost function computes its Jacobian.
enum class CollocationJacobian {
  kTape,      // TapeCollocationCost
  kAutoDiff,  // DynamicAutoDiffCostFunction, stride kJetStride (the reference)
};

// Finds the blocks `compute` reads by running it in double over `values`, then wraps it
// as a cost function with `num_residuals` residuals. Returns the blocks in order.
// `cache` (optional, must outlive the cost function) shares local derivatives.
template <class Problem, class Computation>
ceres::CostFunction* CreateCollocationCost(
    const Problem& problem, const CrossGridMap& map, int num_residuals,
    Computation compute, const std::function<double*(const BlockRef&)>& values,
    const std::function<int(const BlockRef&)>& size, std::vector<BlockRef>* blocks,
    LocalDerivativeCache* cache = nullptr,
    CollocationJacobian jacobian = CollocationJacobian::kTape) {
  BlockTable table;
  {
    TrajectoryEvaluator<double, Problem> planner(problem, map, [&](const BlockRef& b) {
      table.Add(b);
      return static_cast<const double*>(values(b));
    });
    std::vector<double> scratch(num_residuals);
    compute(planner, scratch.data());
  }
  *blocks = table.blocks();
  if (jacobian == CollocationJacobian::kTape) {
    std::vector<int> sizes;
    for (const BlockRef& b : *blocks) sizes.push_back(size(b));
    return new TapeCollocationCost<Problem, Computation>(problem, map, table, compute,
                                                         cache, sizes, num_residuals);
  }
  using Functor = CollocationFunctor<Problem, Computation>;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<Functor, kJetStride>(
      new Functor(problem, map, table, compute, cache));
  for (const BlockRef& b : *blocks) cost->AddParameterBlock(size(b));
  cost->SetNumResiduals(num_residuals);
  return cost;
}

// Box bounds of the free components of one parameter block as hinge residuals,
// r_k = violation_k / scale_k, with the exact (piecewise constant) Jacobian. With
// `function_itself` (sparsity probes) r_k = (x_k - reference) / scale_k everywhere.
class BoundViolationCost : public ceres::CostFunction {
 public:
  struct Component {
    int index;  // within the parameter block
    ScalarBounds bounds;
    double scale;
  };

  BoundViolationCost(int block_size, std::vector<Component> components,
                     bool function_itself = false)
      : block_size_(block_size),
        components_(std::move(components)),
        function_itself_(function_itself) {
    set_num_residuals(static_cast<int>(components_.size()));
    mutable_parameter_block_sizes()->push_back(block_size_);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    if (want_jacobian)
      std::fill(jacobians[0], jacobians[0] + num_residuals() * block_size_, 0.0);
    for (int r = 0; r < num_residuals(); ++r) {
      const Component& c = components_[r];
      const double x = parameters[0][c.index];
      const double reference = c.bounds.lower > -kUnbounded ? c.bounds.lower : 0.0;
      const bool active = function_itself_ || x < c.bounds.lower || x > c.bounds.upper;
      residuals[r] = (function_itself_ ? x - reference : Hinge(x, c.bounds)) / c.scale;
      if (want_jacobian && active)
        jacobians[0][r * block_size_ + c.index] = 1.0 / c.scale;
    }
    return true;
  }

 private:
  int block_size_;
  std::vector<Component> components_;
  bool function_itself_;
};

// The homotopy's upper bound on the objective state at the final node:
// r = max(x_k - target, 0) / scale, target read through a pointer so that it can move
// between solves.
class ObjectiveBoundCost : public ceres::CostFunction {
 public:
  ObjectiveBoundCost(int block_size, int component, const double* target, double scale)
      : block_size_(block_size), component_(component), target_(target), scale_(scale) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(block_size_);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double excess = parameters[0][component_] - *target_;
    residuals[0] = excess > 0 ? excess / scale_ : 0.0;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + block_size_, 0.0);
      if (excess > 0) jacobians[0][component_] = 1.0 / scale_;
    }
    return true;
  }

 private:
  int block_size_, component_;
  const double* target_;
  double scale_;
};

// Smoothness of one quantity sequence (a group's states over its nodes, or the controls
// over their control points) at three consecutive points a, b, c:
//   r_k = w * (c_a x_a[k] + c_b x_b[k] + c_c x_c[k]) / scale_k,
//   c_a = 2 h_bc / (h_ab + h_bc), c_b = -2, c_c = 2 h_ab / (h_ab + h_bc),
// the second divided difference times h_ab h_bc (x_a - 2 x_b + x_c on equal spacing),
// so r is dimensionless and independent of T. The weight w is read through a pointer:
// it can be changed between solves (0 switches the block off) without rebuilding.
struct SecondDifferenceCost {
  struct Component {
    int index;     // in the parameter block
    double scale;  // characteristic size of the quantity
  };
  SecondDifferenceCost(std::vector<Component> components, double h_ab, double h_bc,
                       const double* weight)
      : components_(std::move(components)),
        c_a_(2 * h_bc / (h_ab + h_bc)),
        c_c_(2 * h_ab / (h_ab + h_bc)),
        weight_(weight) {}

  template <typename T>
  bool operator()(T const* const* x, T* residuals) const {
    for (size_t k = 0; k < components_.size(); ++k) {
      const int i = components_[k].index;
      residuals[k] = (*weight_) * (c_a_ * x[0][i] - 2.0 * x[1][i] + c_c_ * x[2][i]) /
                     components_[k].scale;
    }
    return true;
  }

  // `tau_a`, `tau_b`, `tau_c`: the three points' normalized times (increasing).
  static ceres::CostFunction* Create(int block_size, std::vector<Component> components,
                                     double tau_a, double tau_b, double tau_c,
                                     const double* weight) {
    const int num_residuals = static_cast<int>(components.size());
    auto* cost = new ceres::DynamicAutoDiffCostFunction<SecondDifferenceCost, 16>(
        new SecondDifferenceCost(std::move(components), tau_b - tau_a, tau_c - tau_b,
                                 weight));
    for (int b = 0; b < 3; ++b) cost->AddParameterBlock(block_size);
    cost->SetNumResiduals(num_residuals);
    return cost;
  }

 private:
  std::vector<Component> components_;
  double c_a_, c_c_;
  const double* weight_;
};

}  // namespace ttc

#endif  // TTC_RESIDUALS_COLLOCATION_RESIDUALS_H_
