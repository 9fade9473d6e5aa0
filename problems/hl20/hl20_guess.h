// The documented initial guess of the HL-20 problem: translational states linear in
// time between stated initial and final values; the attitude built from them (alpha
// linear, beta and bank zero) through the quaternion convention of model.md section 3;
// body rates zero; controls linear between stated values.
#ifndef TTC_PROBLEMS_HL20_HL20_GUESS_H_
#define TTC_PROBLEMS_HL20_HL20_GUESS_H_

#include <array>

#include "problems/hl20/dynamics.h"
#include "src/variable_layout.h"

namespace ttc::hl20 {

struct Hl20Guess {
  // h, phi, lambda, V, gamma, psi (SI, rad) at t = 0 and at t = T.
  std::array<double, kNumTranslationalStates> initial = {
      3000.0, 20.0 * kRadPerDeg, 20.0 * kRadPerDeg, 150.0, -8.0 * kRadPerDeg, 0.0};
  std::array<double, kNumTranslationalStates> final = {
      0.0, 20.1 * kRadPerDeg, 20.1 * kRadPerDeg, 105.0, 0.0, 90.0 * kRadPerDeg};
  double alpha_initial = 5.0 * kRadPerDeg, alpha_final = 15.0 * kRadPerDeg;
  std::array<double, kNumControls> control_initial{}, control_final{};
  double final_time = 150.0;  // s
};

// Fills every node, control point and T of a layout with groups (translational,
// rotational) from the guess.
void FillGuess(const Hl20Guess& guess, VariableLayout* layout);

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_GUESS_H_
