#include "src/check/smoothness.h"

#include <cmath>
#include <cstdio>

namespace ttc {

double TotalVariation(const std::vector<double>& x) {
  double total = 0;
  for (size_t i = 1; i < x.size(); ++i) total += std::abs(x[i] - x[i - 1]);
  return total;
}

namespace {

QuantityVariation Variation(const std::string& group, const NamedQuantity& q,
                            const std::vector<double>& x) {
  QuantityVariation v;
  v.group = group;
  v.name = q.name;
  v.points = static_cast<int>(x.size());
  v.total = TotalVariation(x);
  v.scaled = v.total / q.scale;
  v.net = x.empty() ? 0 : std::abs(x.back() - x.front());
  return v;
}

}  // namespace

std::vector<QuantityVariation> TotalVariations(const ProblemSpec& spec,
                                               const VariableLayout& layout) {
  std::vector<QuantityVariation> out;
  for (int g = 0; g < layout.num_groups(); ++g) {
    const int nodes = layout.grid(g).num_nodes();
    for (int k = 0; k < layout.num_states(g); ++k) {
      std::vector<double> x(nodes);
      for (int n = 0; n < nodes; ++n) x[n] = layout.state(g, n)[k];
      out.push_back(Variation(spec.groups[g].name, spec.groups[g].states[k], x));
    }
  }
  for (int k = 0; k < layout.num_controls(); ++k) {
    std::vector<double> x(layout.num_control_points());
    for (int n = 0; n < layout.num_control_points(); ++n) x[n] = layout.control(n)[k];
    out.push_back(Variation("controls", spec.controls[k], x));
  }
  return out;
}

nlohmann::json ToJson(const std::vector<QuantityVariation>& variations) {
  nlohmann::json j = nlohmann::json::array();
  for (const QuantityVariation& v : variations) {
    j.push_back({{"group", v.group},
                 {"name", v.name},
                 {"points", v.points},
                 {"total_variation", v.total},
                 {"scaled_total_variation", v.scaled},
                 {"net_change", v.net}});
  }
  return j;
}

std::string Describe(const std::vector<QuantityVariation>& variations) {
  std::string s = "total variation over the nodes / control points (own units):\n";
  for (const QuantityVariation& v : variations) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-14s %-10s %12.5g  (net %.5g, %d points)\n",
                  v.group.c_str(), v.name.c_str(), v.total, v.net, v.points);
    s += line;
  }
  return s;
}

}  // namespace ttc
