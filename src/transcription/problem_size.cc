#include "src/transcription/problem_size.h"

#include <stdexcept>

namespace ttc {

PaperSize CountPaperSize(const std::vector<GroupSize>& groups, int controls,
                         int path_constraints_per_point, int terminal_constraints) {
  if (groups.empty()) throw std::invalid_argument("a scheme needs at least one group");
  PaperSize s{0, 0, 0};
  for (const GroupSize& g : groups) {
    s.nlp_parameters += int64_t{g.states} * (2 * g.segments + 1);
    s.nlp_constraints += int64_t{2} * g.states * g.segments;
  }
  s.nlp_parameters += int64_t{controls} * (4 * groups.front().segments + 1) + 1;
  s.nlp_constraints +=
      int64_t{path_constraints_per_point} * (4 * groups.back().segments + 1) +
      terminal_constraints;
  s.jacobian_dense_elements = s.nlp_parameters * s.nlp_constraints;
  return s;
}

}  // namespace ttc
