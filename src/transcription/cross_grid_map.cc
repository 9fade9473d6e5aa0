#include "src/transcription/cross_grid_map.h"

#include <algorithm>
#include <stdexcept>

namespace ttc {

CrossGridMap::CrossGridMap(std::vector<GroupGrid> grids) : grids_(std::move(grids)) {
  std::vector<SegmentEdges> edges;
  for (const GroupGrid& g : grids_) edges.push_back(g.edges);
  const std::string nesting = ValidateNesting(edges);
  if (!nesting.empty()) throw std::invalid_argument(nesting);

  // Every node of every group on one integer lattice: the common units of all groups.
  const int64_t common = CommonUnits(edges);
  std::vector<std::vector<int64_t>> node_units;  // [k][node], common units
  for (const SegmentEdges& e : edges)
    node_units.push_back(NodeUnits(e.Scaled(common / e.units)));
  const std::vector<int64_t>& lattice_units = node_units.back();
  const int lattice_points = num_lattice_points();
  lattice_of_node_.resize(grids_.size());
  node_of_lattice_.assign(grids_.size(), std::vector<int>(lattice_points, -1));
  for (int k = 0; k < num_groups(); ++k) {
    for (int n = 0; n < grids_[k].num_nodes(); ++n) {
      const auto it =
          std::lower_bound(lattice_units.begin(), lattice_units.end(), node_units[k][n]);
      const int m = static_cast<int>(it - lattice_units.begin());  // nested: exact hit
      lattice_of_node_[k].push_back(m);
      node_of_lattice_[k][m] = n;
    }
  }

  lattice_.resize(grids_.size());
  collocation_.resize(grids_.size());
  for (int k = 0; k < num_groups(); ++k) {
    const SegmentEdges scaled = edges[k].Scaled(common / edges[k].units);
    for (int m = 0; m < lattice_points; ++m) {
      // Exact rational position: lattice m is at local s = (u_m - edge) / width, in
      // integers (on a uniform mesh (m mod 2 r) / (2 r), r = n_fine / n_k).
      GridLocation loc;
      const int64_t u = lattice_units[m];
      loc.segment =
          static_cast<int>(std::upper_bound(scaled.edges.begin(), scaled.edges.end(), u) -
                           scaled.edges.begin() - 1);
      loc.segment = std::clamp(loc.segment, 0, grids_[k].segments - 1);
      loc.s = double(u - scaled.edges[loc.segment]) / double(scaled.width(loc.segment));
      loc.hermite = QuinticHermiteWeights(loc.s);
      loc.quartic = QuarticControlWeights(loc.s);
      lattice_[k].push_back(loc);
    }
    collocation_[k].resize(grids_.size());
    for (int g = 0; g < num_groups(); ++g) {
      for (int p = 0; p < 2 * grids_[g].segments; ++p) {
        if (k == g) {
          GridLocation loc;
          loc.segment = p / 2;
          loc.s = p % 2 == 0 ? kCollocationA : kCollocationB;
          loc.hermite = QuinticHermiteWeights(loc.s);
          loc.quartic = QuarticControlWeights(loc.s);
          collocation_[k][g].push_back(loc);
        } else {
          collocation_[k][g].push_back(Locate(k, grids_[g].collocation_tau[p]));
        }
      }
    }
  }
}

GridLocation CrossGridMap::Locate(int k, double tau) const {
  GridLocation loc;
  loc.segment = grids_[k].SegmentOf(tau, &loc.s);
  loc.hermite = QuinticHermiteWeights(loc.s);
  loc.quartic = QuarticControlWeights(loc.s);
  return loc;
}

}  // namespace ttc
