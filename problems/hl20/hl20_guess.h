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
#include <optional>
#include <string>
#include <vector>

#include "problems/hl20/dynamics.h"
#include "src/transcription/problem_spec.h"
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

// The guess with its end values replaced by the problem's boundary conditions where
// these fix them (a file whose final_conditions.psi_deg is 0 is guessed to end at 0 even
// if its guess section still says 90).
Hl20Guess WithBoundaryValues(const Hl20Guess& guess, const ProblemSpec& spec);

// A guess that follows the geometry (issue 19): a ground track from the initial to the
// final point honouring both headings (a Dubins-like path: a turn, a straight leg, a
// turn, of radius V^2 / (g tan max_bank) at the guess's mean speed, heading inside its
// bounds, the shortest such), the bank's roll-in spread over `roll_in` metres of track
// (1.5 times more until the body rates are within 90% of their bounds)
// so the body rates stay small; the altitude falls as (1 - s/L)^2 (gamma from its
// slope, 0 at touchdown) from the h(0) the energy budget asks for at the glide ratio
// CL/CD of the maximum-lift trim at the mean alpha, h(0) + V0^2/2g = hf + Vf^2/2g + L/E;
// the energy height falls linearly with distance, V from it; time from ds/dt = V cos
// gamma; alpha linear in time; bank atan(V^2 kappa / g) from the track's curvature;
// attitude, body rates and controls derived as in the linear guess.
struct TrackSettings {
  double max_bank = 30.0 * kRadPerDeg;
  double roll_in = 3000.0;  // m
};

class TrackGuess {
 public:
  // nullopt when no turn-straight-turn path stays inside the heading bounds.
  static std::optional<TrackGuess> Make(const Hl20Guess& ends, const ProblemSpec& spec,
                                        const TrackSettings& settings = {});
  void State(double tau, double* x) const;
  void Controls(double tau, double* u) const;
  double final_time() const { return final_time_; }
  // "RSL track 21.3 km (turn radius 3.1 km), h(0) 5.1 km, T 140 s"
  std::string Describe() const;
  // Fills a layout as FillGuess does.
  void Fill(VariableLayout* layout) const;

 private:
  struct Sample {
    double s, t, h, phi, lambda, V, gamma, psi, sigma;
  };
  Sample At(double tau) const;
  void Attitude(double tau, double* x, double* e) const;

  std::vector<Sample> samples_;  // in increasing s (and t)
  double alpha_initial_ = 0, alpha_final_ = 0, final_time_ = 0;
  std::string describe_;
};

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_GUESS_H_
