// The documented initial guess of the HL-20 problem (model.md section 5 leaves it open;
// solve-strategy.md: a physically consistent attitude beats a linear one):
// - translational states linear in time between stated initial and final values;
// - alpha linear in time between stated values, sideslip zero, bank from the guessed
//   turn rate, sigma = atan(V dpsi/dt / g) (a level coordinated turn);
// - the quaternion built from (gamma, psi, alpha, 0, sigma), model.md section 3;
// - body rates from the time derivative of that attitude (inverse of eq. 8);
// - controls: the maximum-lift pitch trim at the guessed alpha (problems/hl20/trim.h),
// clipped
//   to a fraction of the lower-flap travel so that the guess is not on the bounds.
#ifndef TTC_PROBLEMS_HL20_HL20_GUESS_H_
#define TTC_PROBLEMS_HL20_HL20_GUESS_H_

#include <array>

#include "problems/hl20/dynamics.h"
#include "src/transcription/variable_layout.h"

namespace ttc::hl20 {

struct Hl20Guess {
  // h, phi, lambda, V, gamma, psi (SI, rad) at t = 0 and at t = T.
  std::array<double, kNumTranslationalStates> initial = {
      7000.0, 20.0 * kRadPerDeg, 20.0 * kRadPerDeg, 160.0, -20.0 * kRadPerDeg, 0.0};
  std::array<double, kNumTranslationalStates> final = {
      0.0, 20.1 * kRadPerDeg, 20.1 * kRadPerDeg, 105.0, 0.0, 90.0 * kRadPerDeg};
  double alpha_initial = 8.0 * kRadPerDeg, alpha_final = 15.0 * kRadPerDeg;
  double final_time = 150.0;  // s
};

// Full state of the guess at normalized time tau in [0, 1].
void GuessState(const Hl20Guess& guess, double tau, double* x);
// Controls of the guess at normalized time tau.
void GuessControls(const Hl20Guess& guess, double tau, double* u);

// Fills every node, control point and T of a layout with groups (translational,
// rotational) from the guess.
void FillGuess(const Hl20Guess& guess, VariableLayout* layout);

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_GUESS_H_
