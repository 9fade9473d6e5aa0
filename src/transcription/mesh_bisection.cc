#include "src/transcription/mesh_bisection.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace ttc {
namespace {

// Every group on `units`, and each segment split where `marked`: widths stay even
// because the lattice is doubled whenever a half would have an odd width.
class EdgeSet {
 public:
  explicit EdgeSet(const std::vector<SegmentEdges>& edges) {
    units_ = CommonUnits(edges);
    for (const SegmentEdges& e : edges) edges_.push_back(e.Scaled(units_ / e.units).edges);
  }

  int groups() const { return static_cast<int>(edges_.size()); }
  const std::vector<int64_t>& edges(int g) const { return edges_[g]; }

  // Splits segment i of group g in two; returns the index of the second half.
  void Split(int g, int i) {
    if ((edges_[g][i + 1] - edges_[g][i]) % 4 != 0) Double();
    const int64_t centre = (edges_[g][i] + edges_[g][i + 1]) / 2;
    edges_[g].insert(edges_[g].begin() + i + 1, centre);
  }

  // The smallest lattice with every node (ends and centres) on it.
  std::vector<SegmentEdges> Reduced() const {
    int64_t common = units_;
    for (const std::vector<int64_t>& e : edges_) {
      for (size_t k = 0; k + 1 < e.size(); ++k) {
        common = std::gcd(common, e[k]);
        common = std::gcd(common, (e[k] + e[k + 1]) / 2);
      }
    }
    std::vector<SegmentEdges> out;
    for (const std::vector<int64_t>& e : edges_) {
      SegmentEdges s{units_ / common, {}};
      for (int64_t v : e) s.edges.push_back(v / common);
      out.push_back(std::move(s));
    }
    return out;
  }

 private:
  void Double() {
    if (units_ > (int64_t{1} << 60)) throw std::overflow_error("mesh lattice too fine");
    units_ *= 2;
    for (std::vector<int64_t>& e : edges_) {
      for (int64_t& v : e) v *= 2;
    }
  }

  int64_t units_ = 0;
  std::vector<std::vector<int64_t>> edges_;
};

}  // namespace

std::vector<SegmentEdges> BisectSegments(const std::vector<SegmentEdges>& edges,
                                         const std::vector<std::vector<bool>>& split) {
  const std::string nested = ValidateNesting(edges);
  if (!nested.empty()) throw std::invalid_argument("BisectSegments: " + nested);
  if (split.size() != edges.size())
    throw std::invalid_argument("BisectSegments: one split list per group");
  for (size_t g = 0; g < edges.size(); ++g) {
    if (static_cast<int>(split[g].size()) != edges[g].segments()) {
      throw std::invalid_argument("BisectSegments: group " + std::to_string(g) + " has " +
                                  std::to_string(edges[g].segments()) + " segments, " +
                                  std::to_string(split[g].size()) + " flags");
    }
  }
  EdgeSet set(edges);
  for (int g = 0; g < set.groups(); ++g) {
    for (int i = edges[g].segments() - 1; i >= 0; --i) {  // back to front: indices hold
      if (split[g][i]) set.Split(g, i);
    }
  }
  // Nesting, coarse to fine: a finer segment holding a coarser edge inside it, or a
  // coarser centre anywhere but at its own centre, is split until none does.
  for (int g = 1; g < set.groups(); ++g) {
    bool changed = true;
    while (changed) {
      changed = false;
      const std::vector<int64_t>& coarse = set.edges(g - 1);
      std::vector<int64_t> required_nodes;
      for (size_t k = 0; k + 1 < coarse.size(); ++k) {
        required_nodes.push_back((coarse[k] + coarse[k + 1]) / 2);
      }
      for (int i = static_cast<int>(set.edges(g).size()) - 2; i >= 0; --i) {
        const int64_t a = set.edges(g)[i], b = set.edges(g)[i + 1], c = (a + b) / 2;
        const auto inside = [a, b](int64_t v) { return v > a && v < b; };
        const bool edge_inside = std::any_of(coarse.begin(), coarse.end(), inside);
        const bool node_off_centre =
            std::any_of(required_nodes.begin(), required_nodes.end(),
                        [&](int64_t v) { return inside(v) && v != c; });
        if (edge_inside || node_off_centre) {
          set.Split(g, i);
          changed = true;
          break;  // the coarse positions may have been rescaled: look again
        }
      }
    }
  }
  std::vector<SegmentEdges> out = set.Reduced();
  const std::string check = ValidateNesting(out);
  if (!check.empty()) throw std::logic_error("BisectSegments produced: " + check);
  return out;
}

}  // namespace ttc
