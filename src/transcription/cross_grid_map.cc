#include "src/transcription/cross_grid_map.h"

#include <stdexcept>

namespace ttc {

CrossGridMap::CrossGridMap(std::vector<GroupGrid> grids) : grids_(std::move(grids)) {
  std::vector<int> segments;
  for (const GroupGrid& g : grids_) segments.push_back(g.segments);
  const std::string nesting = ValidateNesting(segments);
  if (!nesting.empty()) throw std::invalid_argument(nesting);
  const int fine = grids_.back().segments;
  for (const GroupGrid& g : grids_) ratio_.push_back(fine / g.segments);

  const int lattice_points = num_lattice_points();
  lattice_.resize(grids_.size());
  collocation_.resize(grids_.size());
  for (int k = 0; k < num_groups(); ++k) {
    for (int m = 0; m < lattice_points; ++m) {
      // Exact rational position: lattice m is at local s = (m mod 2 r) / (2 r).
      GridLocation loc;
      const int per_segment = 2 * ratio_[k];
      loc.segment = std::min(m / per_segment, grids_[k].segments - 1);
      loc.s = double(m - loc.segment * per_segment) / per_segment;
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
