// Per-group collocation grids of a multi-rate scheme (model.md section 6), in the
// normalized time tau = t / T in [0, 1] so that a grid does not change with the free
// final time T. Plain values, computed once and passed by const reference.
//
// A group's segments may differ in length (a refined mesh). Their edges sit on an
// integer lattice, edge k at tau = edges[k] / units, with every width even so that the
// centres are on it too: nesting between groups is then decided exactly, in integers.
#ifndef TTC_SRC_TRANSCRIPTION_GRID_H_
#define TTC_SRC_TRANSCRIPTION_GRID_H_

#include <cstdint>
#include <string>
#include <vector>

namespace ttc {

// One group's segment edges in integer units of 1/units of the normalized time.
struct SegmentEdges {
  int64_t units = 0;
  std::vector<int64_t> edges;  // n+1, increasing from 0 to units, widths even

  int segments() const { return static_cast<int>(edges.size()) - 1; }
  int64_t width(int i) const { return edges[i + 1] - edges[i]; }
  bool uniform() const;
  // The same edges on units * factor.
  SegmentEdges Scaled(int64_t factor) const;
  bool operator==(const SegmentEdges& o) const;
  bool operator!=(const SegmentEdges& o) const { return !(*this == o); }
};

// n equal segments: units 2n, edge k at 2k.
SegmentEdges UniformEdges(int segments);

// One state group's grid: n segments, 2n+1 nodes (ends and centres), two collocation
// points per segment, and 4n+1 control points (nodes and collocation points).
struct GroupGrid {
  std::string name;
  int segments = 0;
  SegmentEdges edges;
  bool uniform = true;
  std::vector<double> node_tau;         // 2n+1, increasing
  std::vector<double> collocation_tau;  // 2n: a, b of each segment
  std::vector<double> control_tau;      // 4n+1, increasing

  // Segment i's width in tau, and its inverse (n on a uniform grid, exactly, so that
  // h = T / WidthInverse(i) is T / n there bit for bit).
  double Width(int i) const;
  double WidthInverse(int i) const;
  int num_nodes() const { return 2 * segments + 1; }
  // Segment that contains tau (the last one for tau = 1) and the local s in [0, 1].
  int SegmentOf(double tau, double* local_s) const;
};

// Throws std::invalid_argument naming the group for a non-positive count, or edges that
// do not start at 0, end at units, increase, or have an odd width.
GroupGrid MakeGroupGrid(const std::string& name, int segments);
GroupGrid MakeGroupGrid(const std::string& name, const SegmentEdges& edges);

// Where a coarse grid's points sit on a finer grid: coarse nodes are always fine nodes.
// Index of the fine node at coarse node k (throws std::invalid_argument if it is not).
int FineNodeOfCoarseNode(const GroupGrid& coarse, const GroupGrid& fine, int coarse_node);

// Checks that segment counts are positive and each divides the next finer one (groups
// ordered coarse to fine); returns an empty string or the reason it is not.
std::string ValidateNesting(const std::vector<int>& segments_coarse_to_fine);
// The same for any edges: each group's edges valid (as MakeGroupGrid), every segment
// edge of a coarser group an edge of the next finer group and every centre one of its
// nodes (so that a finer segment never straddles a coarse one, where the controls'
// quartic changes).
std::string ValidateNesting(const std::vector<SegmentEdges>& edges_coarse_to_fine);

// Node positions of `edges` (ends and centres, 2n+1) in its units.
std::vector<int64_t> NodeUnits(const SegmentEdges& edges);

// The edges whose nodes are at `node_tau` (2n+1 increasing values in [0, 1], ends and
// centres), within `tolerance` in tau: equal segments when they fit, otherwise the
// smallest lattice that holds every node. Empty edges (and *why) when none does.
SegmentEdges EdgesFromNodeTau(const std::vector<double>& node_tau, double tolerance,
                              std::string* why);

// Least common multiple of every group's units (throws std::overflow_error past 2^62).
int64_t CommonUnits(const std::vector<SegmentEdges>& edges);

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_GRID_H_
