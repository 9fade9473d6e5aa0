#include "src/transcription/grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "src/transcription/collocation_weights.h"

namespace ttc {

GroupGrid MakeGroupGrid(const std::string& name, int segments) {
  if (segments <= 0) {
    throw std::invalid_argument("group '" + name + "': segments must be positive, got " +
                                std::to_string(segments));
  }
  GroupGrid g;
  g.name = name;
  g.segments = segments;
  const double h = 1.0 / segments;
  for (int i = 0; i < segments; ++i) {
    const double t0 = i * h;
    g.node_tau.push_back(t0);
    g.node_tau.push_back(t0 + 0.5 * h);
    g.collocation_tau.push_back(t0 + kCollocationA * h);
    g.collocation_tau.push_back(t0 + kCollocationB * h);
    for (int k = 0; k < 4; ++k) g.control_tau.push_back(t0 + kControlPointS[k] * h);
  }
  g.node_tau.push_back(1.0);
  g.control_tau.push_back(1.0);
  return g;
}

int GroupGrid::SegmentOf(double tau, double* local_s) const {
  int i = static_cast<int>(std::floor(tau * segments));
  i = std::clamp(i, 0, segments - 1);
  if (local_s != nullptr) *local_s = tau * segments - i;
  return i;
}

int FineNodeOfCoarseNode(const GroupGrid& coarse, const GroupGrid& fine,
                         int coarse_node) {
  const int ratio = fine.segments / coarse.segments;
  return coarse_node * ratio;  // node k of the coarse grid sits at tau = k / (2 n_coarse)
}

std::string ValidateNesting(const std::vector<int>& segments) {
  if (segments.empty()) return "a scheme needs at least one state group";
  for (size_t i = 0; i < segments.size(); ++i) {
    if (segments[i] <= 0) {
      return "group " + std::to_string(i) + ": segments must be positive, got " +
             std::to_string(segments[i]);
    }
    if (i > 0 && segments[i] % segments[i - 1] != 0) {
      return "group " + std::to_string(i) + ": " + std::to_string(segments[i]) +
             " segments is not a multiple of the coarser group's " +
             std::to_string(segments[i - 1]);
    }
  }
  return "";
}

}  // namespace ttc
