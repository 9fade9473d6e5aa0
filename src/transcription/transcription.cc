#include "src/transcription/transcription.h"

#include <algorithm>

namespace ttc {

std::string ResidualLabel::Name() const {
  std::string name = kind;
  if (!group.empty()) name += "/" + group;
  return name + "/" + std::to_string(index);
}

std::vector<PathPoint> FinestPathPoints(const CrossGridMap& map) {
  const int segments = map.grid(map.num_groups() - 1).segments;
  std::vector<PathPoint> points;
  for (int i = 0; i < segments; ++i) {
    points.push_back({true, 2 * i});
    points.push_back({false, 2 * i});
    points.push_back({true, 2 * i + 1});
    points.push_back({false, 2 * i + 1});
  }
  points.push_back({true, 2 * segments});
  return points;
}

void ApplyBoundaryConditions(const ProblemSpec& spec, VariableLayout* layout) {
  // Components pinned by equal bounds take that value everywhere.
  for (const BlockRef& b : internal::AllBlocks(*layout)) {
    const auto [bounds, scales, names] = internal::BlockBounds(spec, *layout, b);
    double* values = internal::BlockValues(layout, b);
    for (size_t k = 0; k < bounds.size(); ++k) {
      if (bounds[k].lower == bounds[k].upper) values[k] = bounds[k].lower;
    }
  }
  for (const auto& [conditions, at_end] : {std::pair{&spec.initial_conditions, false},
                                           std::pair{&spec.final_conditions, true}}) {
    for (const FixedState& c : *conditions) {
      const auto [group, component] = layout->LocateState(c.state);
      const int node = at_end ? layout->grid(group).num_nodes() - 1 : 0;
      layout->state(group, node)[component] = c.value;
    }
  }
}

std::vector<double> ParameterScales(const ProblemSpec& spec,
                                    const VariableLayout& layout) {
  std::vector<double> all;
  for (const BlockRef& b : internal::AllBlocks(layout)) {
    const auto [bounds, scales, names] = internal::BlockBounds(spec, layout, b);
    all.insert(all.end(), scales.begin(), scales.end());
  }
  return all;
}

namespace internal {

std::vector<BlockRef> AllBlocks(const VariableLayout& layout) {
  std::vector<BlockRef> blocks;
  for (int g = 0; g < layout.num_groups(); ++g) {
    for (int n = 0; n < layout.grid(g).num_nodes(); ++n)
      blocks.push_back({BlockRef::kState, g, n});
  }
  for (int c = 0; c < layout.num_control_points(); ++c)
    blocks.push_back({BlockRef::kControl, 0, c});
  blocks.push_back({BlockRef::kFinalTime, 0, 0});
  return blocks;
}

double* BlockValues(VariableLayout* layout, const BlockRef& b) {
  switch (b.kind) {
    case BlockRef::kState:
      return layout->state(b.group, b.index);
    case BlockRef::kControl:
      return layout->control(b.index);
    default:
      return layout->final_time();
  }
}

int BlockSize(const VariableLayout& layout, const BlockRef& b) {
  switch (b.kind) {
    case BlockRef::kState:
      return layout.num_states(b.group);
    case BlockRef::kControl:
      return layout.num_controls();
    default:
      return 1;
  }
}

std::string BlockGroupName(const VariableLayout& layout, const BlockRef& b) {
  switch (b.kind) {
    case BlockRef::kState:
      return layout.group(b.group).name;
    case BlockRef::kControl:
      return "controls";
    default:
      return "T";
  }
}

BlockQuantities BlockBounds(const ProblemSpec& spec, const VariableLayout& layout,
                            const BlockRef& b) {
  BlockQuantities out;
  auto add = [&out](const NamedQuantity& q, const std::string& where) {
    out.bounds.push_back(q.bounds);
    out.scales.push_back(q.scale);
    out.names.push_back(q.name + where);
  };
  switch (b.kind) {
    case BlockRef::kState:
      for (const NamedQuantity& q : spec.groups[b.group].states) {
        add(q,
            "[" + layout.group(b.group).name + " node " + std::to_string(b.index) + "]");
      }
      break;
    case BlockRef::kControl:
      for (const NamedQuantity& q : spec.controls) {
        add(q, "[control point " + std::to_string(b.index) + "]");
      }
      break;
    default:
      add(spec.final_time, "");
  }
  return out;
}

std::vector<int> ConstantComponents(const ProblemSpec& spec, const VariableLayout& layout,
                                    const BlockRef& b) {
  // Any component whose bounds coincide is constant, and so are boundary conditions.
  std::vector<int> constant;
  const auto [bounds, scales, names] = BlockBounds(spec, layout, b);
  for (int k = 0; k < static_cast<int>(bounds.size()); ++k) {
    if (bounds[k].lower == bounds[k].upper) constant.push_back(k);
  }
  if (b.kind != BlockRef::kState) return constant;
  const int first = spec.first_state_of_group(b.group);
  const int n = layout.num_states(b.group);
  auto collect = [&](const std::vector<FixedState>& conditions) {
    for (const FixedState& c : conditions) {
      if (c.state >= first && c.state < first + n) constant.push_back(c.state - first);
    }
  };
  if (b.index == 0) collect(spec.initial_conditions);
  if (b.index == layout.grid(b.group).num_nodes() - 1) collect(spec.final_conditions);
  std::sort(constant.begin(), constant.end());
  constant.erase(std::unique(constant.begin(), constant.end()), constant.end());
  return constant;
}

}  // namespace internal
}  // namespace ttc
