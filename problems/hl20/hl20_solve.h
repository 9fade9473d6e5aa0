// One HL-20 solve as `ttc solve` and the solve bench run it: the layout for the scheme,
// the documented guess, the boundary conditions, then RunHomotopy.
#ifndef TTC_PROBLEMS_HL20_HL20_SOLVE_H_
#define TTC_PROBLEMS_HL20_HL20_SOLVE_H_

#include <functional>
#include <memory>

#include "problems/hl20/hl20_problem_file.h"
#include "src/cross_grid_map.h"
#include "src/homotopy.h"
#include "src/variable_layout.h"

namespace ttc::hl20 {

struct Hl20Solution {
  std::unique_ptr<VariableLayout> layout;  // the returned point
  std::unique_ptr<CrossGridMap> map;
  HomotopyResult result;
};

// `settings` as given, with the file's bracket and first step. A standard scheme whose
// segment count divides by 4 gets a fallback start: if its first stage stalls from the
// guess, the two-timescale n/4 x 4 first stage (same fine grid) is solved from the guess
// and carried over (src/scheme_transfer.h).
Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress);

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_SOLVE_H_
