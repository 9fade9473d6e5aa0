// The homotopy's objective step (issue 15 item 2): an augmented-Lagrangian outer loop
// whose subproblems are nonlinear least squares Levenberg-Marquardt solves,
//   minimize 0.5 w ((V(T) - V_ref) / scale_V)^2 + 0.5 sum_rows r_i(x; s_i)^2
// with r_i the shifted constraint rows of residuals/shifted_constraint_cost.h (defects
// and terminal equalities, path intervals), the variable bounds as Ceres bounds, V_ref
// below any attainable value (so the first term is a locally linear objective of slope w
// (V - V_ref) / scale_V^2), and w = 1 / rho. After each subproblem: when the
// infeasibility fell enough, the multipliers take the first-order update s <- r;
// otherwise w falls (rho rises) and the multipliers are rescaled with it. Stops when
// the point is feasible at the homotopy's tolerances and V(T) moved less than a
// tolerance over the last outer iteration. The multiplier estimates stay internal.
#ifndef TTC_SRC_SOLVE_OBJECTIVE_STEP_H_
#define TTC_SRC_SOLVE_OBJECTIVE_STEP_H_

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "residuals/shifted_constraint_cost.h"
#include "src/solve/solver_options.h"
#include "src/transcription/transcription.h"

namespace ttc {

struct ObjectiveStepSettings {
  double weight = 1e-4;             // initial w = 1 / rho
  double weight_reduction = 0.1;    // w *= this when the infeasibility did not fall
  double required_decrease = 0.25;  // ... by this factor over one outer iteration
  double min_weight = 1e-14;
  int outer_iterations = 30;
  int inner_iterations = 100;  // each subproblem, warm-started
  // Converged: feasible and |V(T) change| over one outer iteration below this, in units
  // of the objective state's scale.
  double objective_tolerance = 1e-5;
  // V_ref = V - this x the state's scale, V at the start of each subproblem.
  double reference_offset = 1.0;
};

struct ObjectiveStepOutcome {
  bool converged = false;
  int outer_iterations = 0;
  double final_weight = 0;
};

namespace internal {

// One outer iteration's record, as the caller (RunHomotopy) keeps it.
struct ObjectiveStepRecord {
  bool feasible = false;
  double objective = 0;
  double infeasibility = 0;  // max scaled constraint residual
};

}  // namespace internal

// `layout` holds a feasible point on entry (variable bounds are clamped before the
// first subproblem) and the last subproblem's point on return: not necessarily feasible,
// the caller polishes it. `record(stage, iterations, seconds)` checks and records the
// current point.
template <class Problem>
ObjectiveStepOutcome RunObjectiveStep(
    const Problem& problem, const CrossGridMap& map, VariableLayout* layout,
    const ObjectiveStepSettings& settings, SolverSettings solver,
    const std::vector<ceres::IterationCallback*>& callbacks,
    const std::function<bool()>& stop_requested,
    const std::function<internal::ObjectiveStepRecord(const std::string&, int, double)>&
        record) {
  const ProblemSpec& spec = problem.spec();
  const VariableLayout::StateLocation where = layout->LocateState(spec.objective_state);
  const int last = layout->grid(where.group).num_nodes() - 1;
  const double start_value = layout->state(where.group, last)[where.component];
  const double objective_scale = spec.state(spec.objective_state).scale;

  // The objective row: ObjectiveBoundCost's hinge (V - V_ref) / bound_scale, always
  // active with V_ref this far below, rescaled by the weight to the state's scale.
  double reference = start_value - settings.reference_offset * objective_scale;
  TranscriptionOptions options;
  options.bounds = BoundsMode::kCeresBounds;
  options.constraint_functions = true;
  options.objective_upper_bound = &reference;
  Transcription functions = BuildTranscription(problem, map, layout, options);

  double weight = settings.weight;
  const double rescale = spec.objective_bound_scale / objective_scale;
  double row_weight = weight * rescale * rescale;

  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = functions.local_derivatives.get();
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem sub(problem_options);
  ceres::Problem& source = *functions.problem;
  for (double* values : functions.parameter_blocks) {
    const int size = source.ParameterBlockSize(values);
    sub.AddParameterBlock(values, size);
    if (source.IsParameterBlockConstant(values)) {
      sub.SetParameterBlockConstant(values);
      continue;
    }
    if (const ceres::Manifold* m = source.GetManifold(values))
      sub.SetManifold(values, const_cast<ceres::Manifold*>(m));
    for (int k = 0; k < size; ++k) {
      const double lower = source.GetParameterLowerBound(values, k);
      const double upper = source.GetParameterUpperBound(values, k);
      // Ceres refuses a start outside its bounds; the point is feasible to 1e-6.
      values[k] = std::min(std::max(values[k], lower), upper);
      if (lower > -std::numeric_limits<double>::max())
        sub.SetParameterLowerBound(values, k, lower);
      if (upper < std::numeric_limits<double>::max())
        sub.SetParameterUpperBound(values, k, upper);
    }
  }

  // The shifted rows, their multipliers, and the wrappers (owned here).
  struct Block {
    ceres::ResidualBlockId id;
    std::vector<ShiftedConstraintCost::Row> rows;
    std::vector<double> shifts;
  };
  std::vector<std::unique_ptr<Block>> blocks;
  std::vector<std::unique_ptr<ceres::CostFunction>> wrappers;
  auto row_of = [](const NamedQuantity& q) {
    ShiftedConstraintCost::Row row;
    row.equality = q.bounds.lower == q.bounds.upper;
    row.lower = q.bounds.lower / q.scale;
    row.upper = q.bounds.upper / q.scale;
    return row;
  };
  for (const ResidualLabel& label : functions.residuals) {
    const ceres::CostFunction* inner = source.GetCostFunctionForResidualBlock(label.id);
    std::vector<double*> parameters;
    source.GetParameterBlocksForResidualBlock(label.id, &parameters);
    if (label.kind == "objective_bound") {
      wrappers.push_back(std::make_unique<WeightedCost>(inner, &row_weight));
      sub.AddResidualBlock(wrappers.back().get(), nullptr, parameters);
      continue;
    }
    auto block = std::make_unique<Block>();
    const int m = inner->num_residuals();
    if (label.kind == "defect") {
      block->rows.assign(m, ShiftedConstraintCost::Row{true, 0.0, 0.0});
    } else if (label.kind == "path") {
      for (const NamedQuantity& q : spec.path_constraints)
        block->rows.push_back(row_of(q));
    } else if (label.kind == "terminal") {
      for (const NamedQuantity& q : spec.terminal_constraints)
        block->rows.push_back(row_of(q));
    } else {
      continue;  // no other kinds with Ceres bounds and no smoothing
    }
    block->shifts.assign(m, 0.0);
    wrappers.push_back(std::make_unique<ShiftedConstraintCost>(inner, block->rows,
                                                               block->shifts.data()));
    block->id = sub.AddResidualBlock(wrappers.back().get(), nullptr, parameters);
    blocks.push_back(std::move(block));
  }

  ObjectiveStepOutcome outcome;
  double previous_objective = start_value;
  double previous_infeasibility = std::numeric_limits<double>::infinity();
  std::vector<double> r;
  for (int outer = 0; outer < settings.outer_iterations; ++outer) {
    if (stop_requested && stop_requested()) break;
    reference = layout->state(where.group, last)[where.component] -
                settings.reference_offset * objective_scale;
    const auto start = std::chrono::steady_clock::now();
    solver.max_iterations = settings.inner_iterations;
    ceres::Solver::Options o = MakeSolverOptions(solver);
    o.callbacks = callbacks;
    o.update_state_every_iteration = true;
    ceres::Solver::Summary summary;
    ceres::Solve(o, &sub, &summary);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char stage[40];
    std::snprintf(stage, sizeof stage, "al %g", weight);
    const internal::ObjectiveStepRecord now =
        record(stage, CompletedIterations(summary), seconds);
    outcome.outer_iterations = outer + 1;
    if (stop_requested && stop_requested()) break;
    if (now.feasible && std::abs(now.objective - previous_objective) <=
                            settings.objective_tolerance * objective_scale) {
      outcome.converged = true;
      break;
    }
    previous_objective = now.objective;
    if (now.infeasibility <= settings.required_decrease * previous_infeasibility ||
        now.feasible || weight <= settings.min_weight) {
      // First-order multiplier update: s <- r(x; s) at the subproblem's solution.
      for (const auto& b : blocks) {
        r.resize(b->shifts.size());
        sub.EvaluateResidualBlock(b->id, false, nullptr, r.data(), nullptr);
        std::copy(r.begin(), r.end(), b->shifts.begin());
      }
      previous_infeasibility = now.infeasibility;
    } else {
      // rho up with lambda held: s = lambda / rho scales with w.
      weight *= settings.weight_reduction;
      row_weight = weight * rescale * rescale;
      for (const auto& b : blocks)
        for (double& s : b->shifts) s *= settings.weight_reduction;
    }
  }
  outcome.final_weight = weight;
  return outcome;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_OBJECTIVE_STEP_H_
