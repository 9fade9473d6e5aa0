// How much a collocated trajectory chatters: the total variation sum |x_{i+1} - x_i| of
// every state over its group's nodes and of every control over its control points
// (docs/smoothing.md). A smooth monotone history has the variation |x_end - x_0|; a
// sequence that alternates at the node spacing adds twice its amplitude per node.
#ifndef TTC_SRC_CHECK_SMOOTHNESS_H_
#define TTC_SRC_CHECK_SMOOTHNESS_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/transcription/problem_spec.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

struct QuantityVariation {
  std::string group;  // state group name, or "controls"
  std::string name;   // the state's or control's name
  int points = 0;     // nodes or control points summed over
  double total = 0;   // sum |x_{i+1} - x_i|, the quantity's own units
  double scaled = 0;  // total / the quantity's scale
  double net = 0;     // |x_last - x_first|: the variation of a monotone history
};

// Sum |x[i+1] - x[i]|.
double TotalVariation(const std::vector<double>& x);

// Every state of every group (coarse to fine, in group order), then every control.
std::vector<QuantityVariation> TotalVariations(const ProblemSpec& spec,
                                               const VariableLayout& layout);

nlohmann::json ToJson(const std::vector<QuantityVariation>& variations);
// One line per quantity: group, name, total, net, points.
std::string Describe(const std::vector<QuantityVariation>& variations);

}  // namespace ttc

#endif  // TTC_SRC_CHECK_SMOOTHNESS_H_
