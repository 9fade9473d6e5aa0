#include "src/transcription/scheme.h"

#include <stdexcept>

namespace ttc {

std::string Scheme::Describe() const {
  std::string s = name + " ";
  for (size_t g = 0; g < segments.size(); ++g) {
    s += (g ? "/" : "") + std::to_string(segments[g]);
  }
  if (refined()) s += " (unequal segments)";
  return s;
}

Scheme StandardScheme(int num_groups, int segments) {
  return {"standard", std::vector<int>(num_groups, segments), {}};
}

Scheme TwoTimescaleScheme(int num_groups, int segments, int ratio) {
  Scheme s{"two-timescale", {}, {}};
  // No multiplication past the last group: it could overflow an int.
  for (int g = 0, n = segments; g < num_groups; ++g) {
    s.segments.push_back(n);
    if (g + 1 < num_groups) n *= ratio;
  }
  return s;
}

std::unique_ptr<VariableLayout> MakeLayout(const ProblemSpec& spec,
                                           const Scheme& scheme) {
  if (scheme.segments.size() != spec.groups.size()) {
    throw std::invalid_argument("scheme has " + std::to_string(scheme.segments.size()) +
                                " segment counts for " +
                                std::to_string(spec.groups.size()) + " state groups");
  }
  if (scheme.refined() && scheme.edges.size() != scheme.segments.size()) {
    throw std::invalid_argument("scheme has " + std::to_string(scheme.edges.size()) +
                                " edge lists for " +
                                std::to_string(scheme.segments.size()) + " groups");
  }
  std::vector<StateGroupSpec> groups;
  for (size_t g = 0; g < spec.groups.size(); ++g) {
    StateGroupSpec s{spec.groups[g].name,
                     {},
                     scheme.segments[g],
                     scheme.refined() ? scheme.edges[g] : SegmentEdges{}};
    for (const NamedQuantity& q : spec.groups[g].states) s.states.push_back(q.name);
    groups.push_back(s);
  }
  std::vector<std::string> controls;
  for (const NamedQuantity& q : spec.controls) controls.push_back(q.name);
  return std::make_unique<VariableLayout>(groups, controls);
}

std::unique_ptr<CrossGridMap> MakeCrossGridMap(const VariableLayout& layout) {
  std::vector<GroupGrid> grids;
  for (int g = 0; g < layout.num_groups(); ++g) grids.push_back(layout.grid(g));
  return std::make_unique<CrossGridMap>(grids);
}

Scheme SchemeOfLayout(const std::string& name, const VariableLayout& layout) {
  Scheme s{name, {}, {}};
  bool uniform = true;
  for (int g = 0; g < layout.num_groups(); ++g) {
    s.segments.push_back(layout.grid(g).segments);
    uniform = uniform && layout.grid(g).uniform;
  }
  if (!uniform) {
    for (int g = 0; g < layout.num_groups(); ++g) s.edges.push_back(layout.grid(g).edges);
  }
  return s;
}

PaperSize CountPaperSize(const ProblemSpec& spec, const Scheme& scheme) {
  std::vector<GroupSize> groups;
  for (size_t g = 0; g < spec.groups.size(); ++g) {
    groups.push_back(
        {static_cast<int>(spec.groups[g].states.size()), scheme.segments.at(g)});
  }
  const int path = spec.paper_path_constraints >= 0
                       ? spec.paper_path_constraints
                       : static_cast<int>(spec.path_constraints.size());
  return CountPaperSize(groups, static_cast<int>(spec.controls.size()), path,
                        static_cast<int>(spec.terminal_constraints.size()));
}

}  // namespace ttc
