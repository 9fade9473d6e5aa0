#include "problems/hl20/hl20_guess.h"

#include "problems/hl20/attitude.h"

namespace ttc::hl20 {
namespace {

double Lerp(double a, double b, double tau) { return a + (b - a) * tau; }

}  // namespace

void FillGuess(const Hl20Guess& guess, VariableLayout* layout) {
  *layout->final_time() = guess.final_time;
  for (int g = 0; g < layout->num_groups(); ++g) {
    const GroupGrid& grid = layout->grid(g);
    for (int n = 0; n < grid.num_nodes(); ++n) {
      const double tau = grid.node_tau[n];
      double x[kNumStates];
      for (int k = 0; k < kNumTranslationalStates; ++k) {
        x[k] = Lerp(guess.initial[k], guess.final[k], tau);
      }
      x[kWx] = x[kWy] = x[kWz] = 0.0;
      QuaternionFromAngles(x[kGamma], x[kPsi], Lerp(guess.alpha_initial, guess.alpha_final, tau),
                           0.0, 0.0, x + kE1);
      const int first = g == 0 ? 0 : kNumTranslationalStates;
      for (int k = 0; k < layout->num_states(g); ++k) layout->state(g, n)[k] = x[first + k];
    }
  }
  const GroupGrid& controls = layout->control_grid();
  for (int p = 0; p < layout->num_control_points(); ++p) {
    for (int k = 0; k < layout->num_controls(); ++k) {
      layout->control(p)[k] =
          Lerp(guess.control_initial[k], guess.control_final[k], controls.control_tau[p]);
    }
  }
}

}  // namespace ttc::hl20
