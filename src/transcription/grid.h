// Per-group collocation grids of a multi-rate scheme (model.md section 6), in the
// normalized time tau = t / T in [0, 1] so that a grid does not change with the free
// final time T. Plain values, computed once and passed by const reference.
#ifndef TTC_SRC_TRANSCRIPTION_GRID_H_
#define TTC_SRC_TRANSCRIPTION_GRID_H_

#include <string>
#include <vector>

namespace ttc {

// One state group's grid: n equal segments, 2n+1 nodes (ends and centres), two
// collocation points per segment, and 4n+1 control points (nodes and collocation points).
struct GroupGrid {
  std::string name;
  int segments = 0;
  std::vector<double> node_tau;         // 2n+1, increasing
  std::vector<double> collocation_tau;  // 2n: a, b of each segment
  std::vector<double> control_tau;      // 4n+1, increasing

  double segment_width() const { return 1.0 / segments; }  // in tau
  int num_nodes() const { return 2 * segments + 1; }
  // Segment that contains tau (the last one for tau = 1) and the local s in [0, 1].
  int SegmentOf(double tau, double* local_s) const;
};

GroupGrid MakeGroupGrid(const std::string& name, int segments);

// Where a coarse grid's points sit on a finer grid: coarse nodes are always fine nodes.
// Index of the fine node at coarse node k.
int FineNodeOfCoarseNode(const GroupGrid& coarse, const GroupGrid& fine, int coarse_node);

// Checks that segment counts are positive and each divides the next finer one (groups
// ordered coarse to fine); returns an empty string or the reason it is not.
std::string ValidateNesting(const std::vector<int>& segments_coarse_to_fine);

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_GRID_H_
