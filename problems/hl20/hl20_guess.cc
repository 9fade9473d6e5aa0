#include "problems/hl20/hl20_guess.h"

#include <cmath>

#include "problems/hl20/attitude.h"
#include "problems/hl20/trim.h"

namespace ttc::hl20 {
namespace {

double Lerp(double a, double b, double tau) { return a + (b - a) * tau; }

// Translational states, alpha and bank of the guess at tau.
void GuessAttitude(const Hl20Guess& g, double tau, double* x, double* e) {
  for (int k = 0; k < kNumTranslationalStates; ++k)
    x[k] = Lerp(g.initial[k], g.final[k], tau);
  const double psi_rate = (g.final[kPsi] - g.initial[kPsi]) / g.final_time;
  const double gravity = kEarthMu / ((kEarthRadius + x[kH]) * (kEarthRadius + x[kH]));
  const double sigma = std::atan(x[kV] * psi_rate / gravity);
  const double alpha = Lerp(g.alpha_initial, g.alpha_final, tau);
  QuaternionFromAngles(x[kGamma], x[kPsi], alpha, 0.0, sigma, e);
}

}  // namespace

void GuessState(const Hl20Guess& guess, double tau, double* x) {
  GuessAttitude(guess, tau, x, x + kE1);
  // omega = 2 G(e)^T de/dt with G = [e4 I + [ev x]; -ev^T] (eq. 8 for a unit e).
  const double dtau = 1e-5;
  double xp[kNumStates], xm[kNumStates];
  GuessAttitude(guess, std::min(1.0, tau + dtau), xp, xp + kE1);
  GuessAttitude(guess, std::max(0.0, tau - dtau), xm, xm + kE1);
  const double dt =
      (std::min(1.0, tau + dtau) - std::max(0.0, tau - dtau)) * guess.final_time;
  double de[4];
  for (int k = 0; k < 4; ++k) de[k] = (xp[kE1 + k] - xm[kE1 + k]) / dt;
  const double* e = x + kE1;
  // (e4 I - [ev x]) dev/dt - ev de4/dt
  const double cross[3] = {e[1] * de[2] - e[2] * de[1], e[2] * de[0] - e[0] * de[2],
                           e[0] * de[1] - e[1] * de[0]};
  for (int k = 0; k < 3; ++k) x[kWx + k] = 2.0 * (e[3] * de[k] - cross[k] - e[k] * de[3]);
}

void GuessControls(const Hl20Guess& guess, double tau, double* u) {
  const double alpha = Lerp(guess.alpha_initial, guess.alpha_final, tau);
  const TrimResult trim = MaximumLiftPitchTrim(alpha * kDegPerRad);
  for (int k = 0; k < kNumControls; ++k) u[k] = trim.deflections_deg[k] * kRadPerDeg;
}

void FillGuess(const Hl20Guess& guess, VariableLayout* layout) {
  *layout->final_time() = guess.final_time;
  for (int g = 0; g < layout->num_groups(); ++g) {
    const GroupGrid& grid = layout->grid(g);
    const int first = g == 0 ? 0 : kNumTranslationalStates;
    for (int n = 0; n < grid.num_nodes(); ++n) {
      double x[kNumStates];
      GuessState(guess, grid.node_tau[n], x);
      for (int k = 0; k < layout->num_states(g); ++k)
        layout->state(g, n)[k] = x[first + k];
    }
  }
  const GroupGrid& controls = layout->control_grid();
  for (int p = 0; p < layout->num_control_points(); ++p) {
    GuessControls(guess, controls.control_tau[p], layout->control(p));
  }
}

}  // namespace ttc::hl20
