#include "src/transcription/grid.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "src/transcription/collocation_weights.h"

namespace ttc {

bool SegmentEdges::uniform() const {
  for (int i = 1; i < segments(); ++i) {
    if (width(i) != width(0)) return false;
  }
  return true;
}

SegmentEdges SegmentEdges::Scaled(int64_t factor) const {
  SegmentEdges s{units * factor, edges};
  for (int64_t& e : s.edges) e *= factor;
  return s;
}

bool SegmentEdges::operator==(const SegmentEdges& o) const {
  // The same positions, whatever the units: e / u == e' / u' as e u' == e' u, in 128
  // bits so that no product can overflow.
  if (segments() != o.segments()) return false;
  for (size_t k = 0; k < edges.size(); ++k) {
    if (static_cast<__int128>(edges[k]) * o.units !=
        static_cast<__int128>(o.edges[k]) * units)
      return false;
  }
  return true;
}

SegmentEdges UniformEdges(int segments) {
  SegmentEdges s;
  s.units = 2 * int64_t{segments};
  for (int k = 0; k <= segments; ++k) s.edges.push_back(2 * int64_t{k});
  return s;
}

namespace {

std::string EdgesProblem(const SegmentEdges& e) {
  if (e.segments() < 1) {
    return "segments must be positive, got " + std::to_string(std::max(e.segments(), 0));
  }
  if (e.units <= 0) return "units must be positive";
  if (e.edges.front() != 0 || e.edges.back() != e.units)
    return "edges must run from 0 to the units";
  for (int i = 0; i < e.segments(); ++i) {
    if (e.width(i) <= 0) return "segment " + std::to_string(i) + " has no length";
    if (e.width(i) % 2 != 0)
      return "segment " + std::to_string(i) + " has an odd width (its centre is off)";
  }
  return "";
}

}  // namespace

GroupGrid MakeGroupGrid(const std::string& name, int segments) {
  if (segments <= 0) {
    throw std::invalid_argument("group '" + name + "': segments must be positive, got " +
                                std::to_string(segments));
  }
  return MakeGroupGrid(name, UniformEdges(segments));
}

GroupGrid MakeGroupGrid(const std::string& name, const SegmentEdges& edges) {
  const std::string problem = EdgesProblem(edges);
  if (!problem.empty()) throw std::invalid_argument("group '" + name + "': " + problem);
  GroupGrid g;
  g.name = name;
  g.segments = edges.segments();
  g.edges = edges;
  g.uniform = edges.uniform();
  const double units = static_cast<double>(edges.units);
  for (int i = 0; i < g.segments; ++i) {
    // Uniform grids keep the paper meshes' historical arithmetic (i h, h = 1/n), so their
    // solutions are bit-identical with earlier versions.
    const double h = g.uniform ? 1.0 / g.segments : edges.width(i) / units;
    const double t0 = g.uniform ? i * h : edges.edges[i] / units;
    const double centre =
        g.uniform ? t0 + 0.5 * h : (edges.edges[i] + edges.width(i) / 2) / units;
    g.node_tau.push_back(t0);
    g.node_tau.push_back(centre);
    g.collocation_tau.push_back(t0 + kCollocationA * h);
    g.collocation_tau.push_back(t0 + kCollocationB * h);
    g.control_tau.push_back(t0);
    g.control_tau.push_back(t0 + kControlPointS[1] * h);
    g.control_tau.push_back(g.uniform ? t0 + kControlPointS[2] * h : centre);
    g.control_tau.push_back(t0 + kControlPointS[3] * h);
  }
  g.node_tau.push_back(1.0);
  g.control_tau.push_back(1.0);
  return g;
}

double GroupGrid::Width(int i) const {
  return uniform ? 1.0 / segments
                 : static_cast<double>(edges.width(i)) / static_cast<double>(edges.units);
}

double GroupGrid::WidthInverse(int i) const {
  return uniform ? static_cast<double>(segments)
                 : static_cast<double>(edges.units) / static_cast<double>(edges.width(i));
}

int GroupGrid::SegmentOf(double tau, double* local_s) const {
  if (uniform) {
    int i = static_cast<int>(std::floor(tau * segments));
    i = std::clamp(i, 0, segments - 1);
    if (local_s != nullptr) *local_s = tau * segments - i;
    return i;
  }
  // The last segment start at or before tau (node_tau[2i] is segment i's start).
  int lo = 0, hi = segments - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (node_tau[2 * mid] <= tau) {
      lo = mid;
    } else {
      hi = mid - 1;
    }
  }
  if (local_s != nullptr) *local_s = (tau - node_tau[2 * lo]) / Width(lo);
  return lo;
}

std::vector<int64_t> NodeUnits(const SegmentEdges& edges) {
  std::vector<int64_t> nodes;
  for (int i = 0; i < edges.segments(); ++i) {
    nodes.push_back(edges.edges[i]);
    nodes.push_back(edges.edges[i] + edges.width(i) / 2);
  }
  nodes.push_back(edges.units);
  return nodes;
}

SegmentEdges EdgesFromNodeTau(const std::vector<double>& node_tau, double tolerance,
                              std::string* why) {
  const int nodes = static_cast<int>(node_tau.size());
  if (nodes < 3 || nodes % 2 == 0) {
    *why = "needs 2n+1 node times, got " + std::to_string(nodes);
    return {};
  }
  const int n = (nodes - 1) / 2;
  for (double tau : node_tau) {
    if (!(tau >= -tolerance && tau <= 1 + tolerance)) {
      *why = "node times must lie in [0, T]";
      return {};
    }
  }
  auto fits = [&](const std::vector<double>& tau) {
    for (int k = 0; k < nodes; ++k) {
      if (std::abs(tau[k] - node_tau[k]) > tolerance) return false;
    }
    return true;
  };
  const GroupGrid uniform = MakeGroupGrid("", n);
  if (fits(uniform.node_tau)) return uniform.edges;
  double spacing = 1.0;
  for (int k = 1; k < nodes; ++k)
    spacing = std::min(spacing, node_tau[k] - node_tau[k - 1]);
  if (!(spacing > tolerance)) {
    *why = "node times must increase";
    return {};
  }
  // The finest node spacing is a small multiple j of the lattice's unit.
  for (int j = 1; j <= 64; ++j) {
    const double units = std::round(j / spacing);
    if (!(units <= double(int64_t{1} << 40))) break;
    SegmentEdges e;
    e.units = static_cast<int64_t>(units);
    std::vector<int64_t> at(nodes);
    for (int k = 0; k < nodes; ++k) at[k] = std::llround(node_tau[k] * units);
    bool ok = at.front() == 0 && at.back() == e.units;
    for (int i = 0; ok && i < n; ++i) {
      ok = at[2 * i + 1] - at[2 * i] == at[2 * i + 2] - at[2 * i + 1];
    }
    if (!ok) continue;
    for (int i = 0; i <= n; ++i) e.edges.push_back(at[2 * i]);
    if (!EdgesProblem(e).empty()) continue;
    if (fits(MakeGroupGrid("", e).node_tau)) return e;
  }
  *why = "the node times are not ends and centres of segments on a common lattice";
  return {};
}

int64_t CommonUnits(const std::vector<SegmentEdges>& edges) {
  int64_t common = 1;
  for (const SegmentEdges& e : edges) {
    const int64_t g = std::gcd(common, e.units);
    if (common / g > (int64_t{1} << 62) / e.units)
      throw std::overflow_error(
          "the groups' edge units have no common multiple below 2^62");
    common = common / g * e.units;
  }
  return common;
}

int FineNodeOfCoarseNode(const GroupGrid& coarse, const GroupGrid& fine,
                         int coarse_node) {
  const int64_t common = CommonUnits({coarse.edges, fine.edges});
  const int64_t at = NodeUnits(coarse.edges)[coarse_node] * (common / coarse.edges.units);
  const std::vector<int64_t> fine_nodes =
      NodeUnits(fine.edges.Scaled(common / fine.edges.units));
  const auto it = std::lower_bound(fine_nodes.begin(), fine_nodes.end(), at);
  if (it == fine_nodes.end() || *it != at)
    throw std::invalid_argument("coarse node " + std::to_string(coarse_node) +
                                " is not a node of group '" + fine.name + "'");
  return static_cast<int>(it - fine_nodes.begin());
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

std::string ValidateNesting(const std::vector<SegmentEdges>& edges) {
  if (edges.empty()) return "a scheme needs at least one state group";
  if (std::all_of(edges.begin(), edges.end(), [](const SegmentEdges& e) {
        return e.segments() >= 1 && e.uniform();
      })) {
    std::vector<int> counts;
    for (const SegmentEdges& e : edges) counts.push_back(e.segments());
    const std::string by_counts = ValidateNesting(counts);
    if (!by_counts.empty()) return by_counts;
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    const std::string problem = EdgesProblem(edges[i]);
    if (!problem.empty()) return "group " + std::to_string(i) + ": " + problem;
  }
  for (size_t i = 1; i < edges.size(); ++i) {
    int64_t common = 0;
    try {
      common = CommonUnits({edges[i - 1], edges[i]});
    } catch (const std::overflow_error& e) {
      return "group " + std::to_string(i) + ": " + e.what();
    }
    const SegmentEdges coarse = edges[i - 1].Scaled(common / edges[i - 1].units);
    const SegmentEdges fine = edges[i].Scaled(common / edges[i].units);
    const std::vector<int64_t> fine_nodes = NodeUnits(fine);
    for (int k = 0; k < coarse.segments(); ++k) {
      const int64_t end = coarse.edges[k + 1];
      const int64_t centre = coarse.edges[k] + coarse.width(k) / 2;
      const double tau = static_cast<double>(coarse.edges[k + 1]) / common;
      if (!std::binary_search(fine.edges.begin(), fine.edges.end(), end)) {
        return "group " + std::to_string(i) +
               ": the coarser group's segment edge at t/T = " + std::to_string(tau) +
               " is not one of its segment edges";
      }
      if (!std::binary_search(fine_nodes.begin(), fine_nodes.end(), centre)) {
        return "group " + std::to_string(i) +
               ": the coarser group's segment centre at t/T = " +
               std::to_string(static_cast<double>(centre) / common) +
               " is not one of its nodes";
      }
    }
  }
  return "";
}

}  // namespace ttc
