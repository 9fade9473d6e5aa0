// Carries a multi-rate point onto a scheme whose groups all sit on its finest grid (the
// standard scheme with the same fine segments), with the cross-grid rules of model.md
// section 6: each group's states at the fine nodes from that group's own quintic, the
// controls at the fine control points from the coarse quartic, T unchanged. The result
// represents the same trajectory the source transcription does.
#ifndef TTC_SRC_TRANSCRIPTION_SCHEME_TRANSFER_H_
#define TTC_SRC_TRANSCRIPTION_SCHEME_TRANSFER_H_

#include <stdexcept>

#include "src/transcription/cross_grid_map.h"
#include "src/transcription/trajectory_evaluator.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

template <class Problem>
void TransferToFinestGrid(const Problem& problem, const VariableLayout& from,
                          const CrossGridMap& from_map, VariableLayout* to) {
  const int groups = from_map.num_groups(), fine = groups - 1;
  const int segments = from_map.grid(fine).segments;
  for (int k = 0; k < groups; ++k) {
    if (to->grid(k).edges != from_map.grid(fine).edges) {
      throw std::invalid_argument("TransferToFinestGrid: every target group must have " +
                                  std::to_string(segments) +
                                  " segments, those of the source's finest group");
    }
  }
  TrajectoryEvaluator<double, Problem> source(
      problem, from_map, [&from](const BlockRef& b) { return LayoutBlock(from, b); });
  const int nu = static_cast<int>(problem.spec().controls.size());
  for (int m = 0; m < from_map.num_lattice_points(); ++m) {
    for (int k = 0; k < groups; ++k) {
      const double* x = source.GroupStateAtLattice(k, m);
      std::copy(x, x + to->num_states(k), to->state(k, m));
    }
    const double* u = source.ControlAtLattice(m);
    std::copy(u, u + nu, to->control(2 * m));  // fine node m is control point 2 m
  }
  for (int p = 0; p < 2 * segments; ++p) {
    const double* u = source.ControlAtCollocation(fine, p);
    std::copy(u, u + nu, to->control(CrossGridMap::ControlPointOfCollocation(p)));
  }
  *to->final_time() = *from.final_time();
}

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_SCHEME_TRANSFER_H_
