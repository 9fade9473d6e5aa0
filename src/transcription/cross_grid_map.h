// The explicit map between the grids of a multi-rate scheme (model.md section 6).
//
// Every time the transcription evaluates is either a node of the finest grid (a point of
// the "lattice", index m in [0, 2 n_fine]) or a collocation point (group g, point p =
// 2 i + {0: a, 1: b}). Every node of a coarser group is a lattice point (on the paper's
// uniform meshes group k's node j is lattice point j * n_fine / n_k). Where group k's
// states are needed at a time that is not one of its nodes, they come from k's own
// segment quintic; controls away from their control points come from the quartic through
// the five control points of the enclosing coarsest segment. All those interpolation
// weights are computed here, once.
#ifndef TTC_SRC_TRANSCRIPTION_CROSS_GRID_MAP_H_
#define TTC_SRC_TRANSCRIPTION_CROSS_GRID_MAP_H_

#include <array>
#include <vector>

#include "src/transcription/collocation_weights.h"
#include "src/transcription/grid.h"

namespace ttc {

// Where a time sits in one group's grid, with the weights to interpolate there.
struct GridLocation {
  int segment = 0;
  double s = 0;                     // local position in [0, 1]
  HermiteWeights hermite{};         // state quintic of that group's segment
  std::array<double, 5> quartic{};  // control quartic (coarsest grid only)
};

class CrossGridMap {
 public:
  explicit CrossGridMap(std::vector<GroupGrid> grids);  // coarse to fine

  int num_groups() const { return static_cast<int>(grids_.size()); }
  const GroupGrid& grid(int k) const { return grids_[k]; }
  int num_lattice_points() const { return 2 * grids_.back().segments + 1; }

  bool IsNodeOf(int k, int lattice) const { return node_of_lattice_[k][lattice] >= 0; }
  int NodeOf(int k, int lattice) const { return node_of_lattice_[k][lattice]; }
  int LatticeOfNode(int k, int node) const { return lattice_of_node_[k][node]; }
  // Control-point index for a lattice point that is a node of the coarsest grid, and
  // for a collocation point of the coarsest grid.
  int ControlPointOfLattice(int lattice) const { return 2 * NodeOf(0, lattice); }
  static int ControlPointOfCollocation(int point) { return 2 * point + 1; }

  double LatticeTau(int lattice) const { return grids_.back().node_tau[lattice]; }
  double CollocationTau(int g, int point) const {
    return grids_[g].collocation_tau[point];
  }

  // Group k at lattice point m (m not a node of k).
  const GridLocation& StateAtLattice(int k, int lattice) const {
    return lattice_[k][lattice];
  }
  // Group k at collocation point p of group g (k == g included).
  const GridLocation& StateAtCollocation(int k, int g, int point) const {
    return collocation_[k][g][point];
  }
  // Controls at lattice point m (not a coarsest node) and at a collocation point of a
  // finer group.
  const GridLocation& ControlAtLattice(int lattice) const { return lattice_[0][lattice]; }
  const GridLocation& ControlAtCollocation(int g, int point) const {
    return collocation_[0][g][point];
  }

 private:
  GridLocation Locate(int k, double tau) const;

  std::vector<GroupGrid> grids_;
  std::vector<std::vector<int>> lattice_of_node_;   // [k][node]
  std::vector<std::vector<int>> node_of_lattice_;   // [k][m], -1 where m is not k's node
  std::vector<std::vector<GridLocation>> lattice_;  // [k][m]
  std::vector<std::vector<std::vector<GridLocation>>> collocation_;  // [k][g][p]
};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_CROSS_GRID_MAP_H_
