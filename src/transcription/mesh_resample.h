// Carries a point of one mesh onto another mesh of the same problem (mesh continuation,
// solve-strategy.md) with the source transcription's own interpolants (model.md section
// 6): each group's states at the target's nodes from that group's quintic on the source
// segment holding the node (values and rates at its three nodes), the controls at the
// target's control points from the quartic through the five control points of the
// source's coarse segment, T unchanged. Exact for quintic states (with their rates) and
// quartic controls; a start for the solver, not a solution of the finer mesh.
#ifndef TTC_SRC_TRANSCRIPTION_MESH_RESAMPLE_H_
#define TTC_SRC_TRANSCRIPTION_MESH_RESAMPLE_H_

#include <stdexcept>
#include <string>

#include "src/transcription/collocation_weights.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/trajectory_evaluator.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

// Throws std::invalid_argument (naming what differs) unless both layouts have the same
// groups (names, states) and controls.
template <class Problem>
void ResampleLayout(const Problem& problem, const VariableLayout& from,
                    const CrossGridMap& from_map, VariableLayout* to) {
  if (from.num_groups() != to->num_groups()) {
    throw std::invalid_argument("ResampleLayout: " + std::to_string(from.num_groups()) +
                                " state groups onto " + std::to_string(to->num_groups()));
  }
  for (int g = 0; g < from.num_groups(); ++g) {
    if (from.group(g).name != to->group(g).name ||
        from.group(g).states != to->group(g).states) {
      throw std::invalid_argument("ResampleLayout: group " + std::to_string(g) + " (" +
                                  from.group(g).name + ") differs from the target's (" +
                                  to->group(g).name + ")");
    }
  }
  if (from.control_names() != to->control_names()) {
    throw std::invalid_argument("ResampleLayout: the controls differ");
  }
  TrajectoryEvaluator<double, Problem> source(
      problem, from_map, [&from](const BlockRef& b) { return LayoutBlock(from, b); });
  const double T = *from.final_time();
  for (int g = 0; g < from.num_groups(); ++g) {
    const GroupGrid& grid = from.grid(g);
    for (int n = 0; n < to->grid(g).num_nodes(); ++n) {
      double s = 0;
      const int segment = grid.SegmentOf(to->grid(g).node_tau[n], &s);
      const double h = T / grid.WidthInverse(segment);
      const HermiteWeights w = QuinticHermiteWeights(s);
      double* x = to->state(g, n);
      for (int i = 0; i < from.num_states(g); ++i) x[i] = 0;
      for (int j = 0; j < 3; ++j) {
        const int node = 2 * segment + j;
        const double* xj = from.state(g, node);
        const double* fj = source.RatesAtLattice(from_map.LatticeOfNode(g, node)) +
                           source.first_state(g);
        for (int i = 0; i < from.num_states(g); ++i)
          x[i] += w.value[j] * xj[i] + h * w.slope[j] * fj[i];
      }
    }
  }
  const GroupGrid& coarse = from.control_grid();
  for (int p = 0; p < to->num_control_points(); ++p) {
    double s = 0;
    const int segment = coarse.SegmentOf(to->control_grid().control_tau[p], &s);
    const std::array<double, 5> w = QuarticControlWeights(s);
    double* u = to->control(p);
    for (int i = 0; i < from.num_controls(); ++i) u[i] = 0;
    for (int j = 0; j < 5; ++j) {
      const double* uj = from.control(4 * segment + j);
      for (int i = 0; i < from.num_controls(); ++i) u[i] += w[j] * uj[i];
    }
  }
  *to->final_time() = T;
}

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_MESH_RESAMPLE_H_
