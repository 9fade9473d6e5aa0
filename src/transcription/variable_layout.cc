#include "src/transcription/variable_layout.h"

#include <cassert>
#include <stdexcept>

namespace ttc {

VariableLayout::VariableLayout(std::vector<StateGroupSpec> groups,
                               std::vector<std::string> controls)
    : groups_(std::move(groups)), controls_(std::move(controls)) {
  std::vector<int> segments;
  std::vector<SegmentEdges> edges;
  for (StateGroupSpec& g : groups_) {
    if (g.states.empty()) {
      throw std::invalid_argument("group '" + g.name + "' has no states");
    }
    if (g.edges.edges.empty()) {
      segments.push_back(g.segments);
    } else {
      g.segments = g.edges.segments();
    }
  }
  if (segments.size() == groups_.size()) {
    const std::string nesting = ValidateNesting(segments);
    if (!nesting.empty()) throw std::invalid_argument(nesting);
  }
  for (StateGroupSpec& g : groups_) {
    if (g.edges.edges.empty()) g.edges = UniformEdges(g.segments);
    edges.push_back(g.edges);
  }
  const std::string nesting = ValidateNesting(edges);
  if (!nesting.empty()) throw std::invalid_argument(nesting);
  int offset = 0;
  for (const StateGroupSpec& g : groups_) {
    grids_.push_back(MakeGroupGrid(g.name, g.edges));
    group_offsets_.push_back(offset);
    offset += static_cast<int>(g.states.size()) * (2 * g.segments + 1);
  }
  control_offset_ = offset;
  offset += num_controls() * num_control_points();
  values_.assign(offset + 1, 0.0);  // + T
}

VariableLayout::StateLocation VariableLayout::LocateState(int state) const {
  int group = 0;
  while (group + 1 < num_groups() && state >= num_states(group))
    state -= num_states(group++);
  assert(state >= 0 && state < num_states(group));
  return {group, state};
}

int VariableLayout::num_parameter_blocks() const {
  int blocks = 1 + num_control_points();
  for (const GroupGrid& g : grids_) blocks += g.num_nodes();
  return blocks;
}

int VariableLayout::StateOffset(int group, int node) const {
  assert(group >= 0 && group < num_groups());
  assert(node >= 0 && node < grids_[group].num_nodes());
  return group_offsets_[group] + node * num_states(group);
}

int VariableLayout::ControlOffset(int point) const {
  assert(point >= 0 && point < num_control_points());
  return control_offset_ + point * num_controls();
}

}  // namespace ttc
