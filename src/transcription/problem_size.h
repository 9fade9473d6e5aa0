// Problem size in the paper's counting (Table 1; model.md section 6).
#ifndef TTC_SRC_TRANSCRIPTION_PROBLEM_SIZE_H_
#define TTC_SRC_TRANSCRIPTION_PROBLEM_SIZE_H_

#include <cstdint>
#include <vector>

namespace ttc {

struct GroupSize {
  int states;
  int segments;
};

struct PaperSize {
  int64_t nlp_parameters;
  int64_t nlp_constraints;
  int64_t jacobian_dense_elements;  // parameters x constraints
};

// Groups ordered coarse to fine; controls live on the coarsest grid's 4n+1 points and
// path constraints on the finest grid's 4n+1 points.
//   parameters  = sum_g states_g (2 n_g + 1) + controls (4 n_coarse + 1) + 1 (for T)
//   constraints = sum_g 2 states_g n_g + path (4 n_fine + 1) + terminal
PaperSize CountPaperSize(const std::vector<GroupSize>& groups, int controls,
                         int path_constraints_per_point, int terminal_constraints);

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_PROBLEM_SIZE_H_
