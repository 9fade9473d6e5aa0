// Template part of transcription.h: BuildTranscription<Problem>.
#ifndef TTC_SRC_TRANSCRIPTION_TRANSCRIPTION_IMPL_H_
#define TTC_SRC_TRANSCRIPTION_TRANSCRIPTION_IMPL_H_

#include <functional>
#include <set>

namespace ttc {

namespace internal {

// Bounds, scales and labels of the components of one parameter block.
struct BlockQuantities {
  std::vector<ScalarBounds> bounds;
  std::vector<double> scales;
  std::vector<std::string> names;
};
BlockQuantities BlockBounds(const ProblemSpec& spec, const VariableLayout& layout,
                            const BlockRef& b);
std::vector<int> ConstantComponents(const ProblemSpec& spec, const VariableLayout& layout,
                                    const BlockRef& b);
std::vector<BlockRef> AllBlocks(const VariableLayout& layout);
double* BlockValues(VariableLayout* layout, const BlockRef& b);
int BlockSize(const VariableLayout& layout, const BlockRef& b);
std::string BlockGroupName(const VariableLayout& layout, const BlockRef& b);

}  // namespace internal

// `problem` and `map` must outlive the returned Transcription (its cost functions keep
// references to them); the layout holds the parameter values Ceres works on.
template <class Problem>
Transcription BuildTranscription(const Problem& problem, const CrossGridMap& map,
                                 VariableLayout* layout,
                                 const TranscriptionOptions& options) {
  using internal::BlockSize;
  using internal::BlockValues;
  const ProblemSpec& spec = problem.spec();
  Transcription t;
  // Room for the rates and path constraints at every lattice and collocation point
  // twice over: one evaluation needs at most half of it.
  int num_points = map.num_lattice_points();
  for (int g = 0; g < map.num_groups(); ++g) num_points += 2 * map.grid(g).segments;
  t.local_derivatives = std::make_unique<LocalDerivativeCache>(4 * num_points);
  LocalDerivativeCache* cache = t.local_derivatives.get();
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = cache;
  if (options.evaluation_threads > 1) {
    t.prefetcher = std::make_unique<BlockPrefetcher>(cache, options.evaluation_threads);
    problem_options.evaluation_callback = t.prefetcher.get();
  }
  t.problem = std::make_unique<ceres::Problem>(problem_options);
  ceres::Problem& p = *t.problem;

  // Parameter blocks in layout order, boundary conditions as constant components.
  for (const BlockRef& b : internal::AllBlocks(*layout)) {
    double* values = BlockValues(layout, b);
    const int size = BlockSize(*layout, b);
    p.AddParameterBlock(values, size);
    t.parameter_blocks.push_back(values);
    std::vector<int> constant = internal::ConstantComponents(spec, *layout, b);
    const auto [bounds, scales, names] = internal::BlockBounds(spec, *layout, b);
    if (static_cast<int>(constant.size()) == size) {
      p.SetParameterBlockConstant(values);
    } else if (!constant.empty()) {
      p.SetManifold(values, new ceres::SubsetManifold(size, constant));
    }
    for (int k = 0; k < size; ++k) {
      if (std::find(constant.begin(), constant.end(), k) == constant.end()) {
        t.parameter_names.push_back(names[k]);
      }
    }
    t.constant_components.push_back(constant);
    if (static_cast<int>(constant.size()) == size) continue;
    if (options.bounds == BoundsMode::kCeresBounds) {
      for (int k = 0; k < size; ++k) {
        if (std::find(constant.begin(), constant.end(), k) != constant.end()) continue;
        if (bounds[k].lower > -kUnbounded)
          p.SetParameterLowerBound(values, k, bounds[k].lower);
        if (bounds[k].upper < kUnbounded)
          p.SetParameterUpperBound(values, k, bounds[k].upper);
      }
    } else {
      std::vector<BoundViolationCost::Component> components;
      ResidualLabel label;
      label.kind = "bound";
      label.group = internal::BlockGroupName(*layout, b);
      label.index = b.index;
      for (int k = 0; k < size; ++k) {
        if (std::find(constant.begin(), constant.end(), k) != constant.end()) continue;
        components.push_back({k, bounds[k], scales[k]});
        label.rows.push_back(names[k]);
        label.row_scales.push_back(scales[k]);
      }
      label.id = p.AddResidualBlock(
          new BoundViolationCost(size, components, options.constraint_functions), nullptr,
          values);
      t.residuals.push_back(label);
    }
  }

  auto values = [layout](const BlockRef& b) { return BlockValues(layout, b); };
  auto size = [layout](const BlockRef& b) { return BlockSize(*layout, b); };
  auto add = [&](ceres::CostFunction* cost, const std::vector<BlockRef>& blocks,
                 ResidualLabel label) {
    std::vector<double*> pointers;
    for (const BlockRef& b : blocks) pointers.push_back(BlockValues(layout, b));
    if (t.prefetcher != nullptr) {
      std::vector<bool> constant;
      for (double* values : pointers) constant.push_back(p.IsParameterBlockConstant(values));
      cost = t.prefetcher->Wrap(cost, pointers, constant);
    }
    label.id = p.AddResidualBlock(cost, nullptr, pointers);
    t.residuals.push_back(std::move(label));
  };

  // Defects: 2 x states per segment of each group.
  std::vector<double> inverse_scale;
  for (int k = 0; k < spec.num_states(); ++k) {
    inverse_scale.push_back(spec.final_time.scale / spec.state(k).scale);
  }
  for (int g = 0; g < map.num_groups(); ++g) {
    const int n = static_cast<int>(spec.groups[g].states.size());
    for (int i = 0; i < map.grid(g).segments; ++i) {
      auto compute = [&map, g, i, inverse_scale](auto& ev, auto* r) {
        ComputeDefects(ev, map, g, i, inverse_scale, r);
      };
      std::vector<BlockRef> blocks;
      ceres::CostFunction* cost = CreateCollocationCost(
          problem, map, 2 * n, compute, values, size, &blocks, cache, options.jacobian);
      ResidualLabel label{"defect", spec.groups[g].name, i, {}, {}, nullptr};
      for (const char* c : {"a", "b"}) {
        for (const NamedQuantity& s : spec.groups[g].states) {
          label.rows.push_back(s.name + "@" + c);
          label.row_scales.push_back(s.scale / spec.final_time.scale);
        }
      }
      add(cost, blocks, label);
    }
  }

  // Path constraints at the finest grid's control points.
  const Problem* problem_ptr = &problem;
  const bool probe = options.constraint_functions;
  const std::vector<PathPoint> points = FinestPathPoints(map);
  const int num_path = static_cast<int>(spec.path_constraints.size());
  if (num_path > 0) {
    for (int k = 0; k < static_cast<int>(points.size()); ++k) {
      const PathPoint point = points[k];
      auto compute = [&map, problem_ptr, point, probe](auto& ev, auto* r) {
        ComputePathViolations(ev, *problem_ptr, map, point, r, probe);
      };
      std::vector<BlockRef> blocks;
      ceres::CostFunction* cost =
          CreateCollocationCost(problem, map, num_path, compute, values, size, &blocks,
                                cache, options.jacobian);
      ResidualLabel label{"path", "", k, {}, {}, nullptr};
      for (const NamedQuantity& q : spec.path_constraints) {
        label.rows.push_back(q.name);
        label.row_scales.push_back(q.scale);
      }
      add(cost, blocks, label);
    }
  }

  // Terminal constraints, once.
  const int num_terminal = static_cast<int>(spec.terminal_constraints.size());
  if (num_terminal > 0) {
    auto compute = [&map, problem_ptr, probe](auto& ev, auto* r) {
      ComputeTerminalViolations(ev, *problem_ptr, map, r, probe);
    };
    std::vector<BlockRef> blocks;
    ceres::CostFunction* cost =
        CreateCollocationCost(problem, map, num_terminal, compute, values, size, &blocks,
                              cache, options.jacobian);
    ResidualLabel label{"terminal", "", 0, {}, {}, nullptr};
    for (const NamedQuantity& q : spec.terminal_constraints) {
      label.rows.push_back(q.name);
      label.row_scales.push_back(q.scale);
    }
    add(cost, blocks, label);
  }

  // The homotopy's bound on the objective at the final node.
  if (options.objective_upper_bound != nullptr && spec.objective_state >= 0) {
    const auto [group, component] = layout->LocateState(spec.objective_state);
    const int node = layout->grid(group).num_nodes() - 1;
    const NamedQuantity& q = spec.state(spec.objective_state);
    ResidualLabel label{"objective_bound", spec.groups[group].name,      node,
                        {q.name + "(T)"},  {spec.objective_bound_scale}, nullptr};
    label.id = p.AddResidualBlock(
        new ObjectiveBoundCost(layout->num_states(group), component,
                               options.objective_upper_bound, spec.objective_bound_scale),
        nullptr, layout->state(group, node));
    t.residuals.push_back(label);
  }
  // Smoothing: second differences over consecutive nodes of each group and consecutive
  // control points, labelled by the middle point.
  if (options.smoothing_weight != nullptr) {
    auto add_smoothing = [&](const std::string& group, const std::vector<double>& tau,
                             const std::vector<NamedQuantity>& quantities,
                             const std::function<double*(int)>& block) {
      std::vector<SecondDifferenceCost::Component> components;
      std::vector<std::string> names;
      std::vector<double> scales;
      for (int k = 0; k < static_cast<int>(quantities.size()); ++k) {
        components.push_back({k, quantities[k].scale});
        names.push_back(quantities[k].name + "''");
        scales.push_back(quantities[k].scale);
      }
      const int block_size = static_cast<int>(quantities.size());
      for (int n = 1; n + 1 < static_cast<int>(tau.size()); ++n) {
        ResidualLabel label{"smoothing", group, n, names, scales, nullptr};
        label.id = p.AddResidualBlock(
            SecondDifferenceCost::Create(block_size, components, tau[n - 1], tau[n],
                                         tau[n + 1], options.smoothing_weight),
            nullptr, block(n - 1), block(n), block(n + 1));
        t.residuals.push_back(label);
      }
    };
    for (int g = 0; g < layout->num_groups(); ++g) {
      add_smoothing(spec.groups[g].name, layout->grid(g).node_tau, spec.groups[g].states,
                    [layout, g](int n) { return layout->state(g, n); });
    }
    if (layout->num_controls() > 0) {
      add_smoothing("controls", layout->control_grid().control_tau, spec.controls,
                    [layout](int n) { return layout->control(n); });
    }
  }
  return t;
}

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_TRANSCRIPTION_IMPL_H_
