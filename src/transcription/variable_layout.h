// Owns where every NLP variable of a multi-rate transcription lives (model.md section 6):
// each group's states at its 2n+1 nodes, the controls at the 4n+1 control points of the
// coarsest grid, and the final time T. Nothing else in the program computes offsets.
#ifndef TTC_SRC_TRANSCRIPTION_VARIABLE_LAYOUT_H_
#define TTC_SRC_TRANSCRIPTION_VARIABLE_LAYOUT_H_

#include <string>
#include <vector>

#include "src/transcription/grid.h"

namespace ttc {

struct StateGroupSpec {
  std::string name;
  std::vector<std::string> states;
  int segments = 0;
  // Segment edges of a refined mesh; empty (no edges): `segments` equal segments.
  SegmentEdges edges;
};

class VariableLayout {
 public:
  // Groups ordered coarse to fine, nested (ValidateNesting: on equal segments, each
  // segment count divides the next finer one).
  // Throws std::invalid_argument naming the group when that does not hold.
  VariableLayout(std::vector<StateGroupSpec> groups, std::vector<std::string> controls);

  int num_groups() const { return static_cast<int>(groups_.size()); }
  const StateGroupSpec& group(int g) const { return groups_[g]; }
  const GroupGrid& grid(int g) const { return grids_[g]; }
  const GroupGrid& control_grid() const { return grids_.front(); }
  int num_states(int g) const { return static_cast<int>(groups_[g].states.size()); }
  int num_controls() const { return static_cast<int>(controls_.size()); }
  const std::vector<std::string>& control_names() const { return controls_; }
  int num_control_points() const { return 4 * grids_.front().segments + 1; }

  // Parameter blocks: one per group node, one per control point, one for T.
  double* state(int group, int node) { return &values_[StateOffset(group, node)]; }
  const double* state(int group, int node) const {
    return &values_[StateOffset(group, node)];
  }
  double* control(int point) { return &values_[ControlOffset(point)]; }
  const double* control(int point) const { return &values_[ControlOffset(point)]; }
  double* final_time() { return &values_.back(); }
  const double* final_time() const { return &values_.back(); }

  // Where component `state` of the full state vector (all groups, in group order) lives.
  struct StateLocation {
    int group;
    int component;
  };
  StateLocation LocateState(int state) const;

  int num_parameters() const { return static_cast<int>(values_.size()); }
  int num_parameter_blocks() const;
  // Flat index of the first entry of each block (for labelling Jacobian columns).
  int StateOffset(int group, int node) const;
  int ControlOffset(int point) const;
  int FinalTimeOffset() const { return num_parameters() - 1; }

 private:
  std::vector<StateGroupSpec> groups_;
  std::vector<std::string> controls_;
  std::vector<GroupGrid> grids_;
  std::vector<int> group_offsets_;  // first entry of each group's node states
  int control_offset_ = 0;
  std::vector<double> values_;
};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_VARIABLE_LAYOUT_H_
