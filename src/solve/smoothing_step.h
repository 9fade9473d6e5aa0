// Smoothing inside the feasible set (issue 14 item 3, docs/smoothing.md "Null-space
// steps"): at a feasible point x with active set A (equalities, active inequalities and
// variable bounds, the objective bound among them: src/check/multipliers.h), the step d
// in the scaled variables y = x / s_x that solves the sparse linear least squares
//   min_d || r_S + L d ||^2 + rho || J_A d - b_A ||^2 + rho d_obj^2 + mu || d ||^2
// where r_S = L x are the chosen smoothing rows (scaled second differences,
// SecondDifferenceCost, linear in x), b_A moves each active row onto its bound and d_obj
// is the objective state's final value (held: the V(T) bound stays where the homotopy
// left it). With rho >> |L|^2 this is the equality-constrained step "minimize S(x + d)
// subject to J_A d = b_A" to O(|L|^2 / rho), and mu is a trust region. An inactive
// inequality row that the linearized step takes past its bound joins A at that bound
// and the step is solved again (a few passes, max_passes). One SuiteSparseQR
// factorization of the stacked matrix per pass (no normal equations,
// whose condition number would be squared: rho enters as sqrt(rho)). Then a short
// Levenberg-Marquardt polish on the homotopy's own transcription, under the same bound,
// restores feasibility against the constraints' curvature; the step is kept only if that
// polish is feasible and S fell, else the point is restored and mu raised.
#ifndef TTC_SRC_SOLVE_SMOOTHING_STEP_H_
#define TTC_SRC_SOLVE_SMOOTHING_STEP_H_

#include <algorithm>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "src/check/smoothness.h"
#include "src/transcription/transcription.h"

namespace ttc {

struct NullSpaceSmoothingSettings {
  int max_steps = 0;  // step attempts, accepted or not; 0: no stage
  // States and controls whose second differences make S (by name); empty: all of them.
  std::vector<std::string> quantities;
  double constraint_weight = 1e12;  // rho
  // mu: S's rows are O(1) in the scaled variables; on HL-20 6/24 steps with mu < 10
  // (|d|_inf > 0.13 of a scale) left points the polish did not restore
  // (docs/smoothing.md).
  double initial_damping = 10;
  double damping_increase = 10;    // on a rejected step
  double damping_decrease = 0.3;   // on an accepted one
  double min_decrease = 1e-3;      // S must fall by this fraction to accept
  double active_tolerance = 1e-6;  // scaled, as MultiplierOptions::active_tolerance
  int polish_iterations = 200;     // each polish (the homotopy's step solver)
  // Least-squares solves per step: inactive inequality rows (bounds of the variables
  // among them) that the linearized step takes past a bound join A there each time.
  int max_passes = 10;
  // Before the polish: this many Gauss-Newton corrections onto the active constraints
  // from the moved point, each the same least squares without the smoothing rows (the
  // minimum-norm |d| with J_A d = b_A, mu = correction_damping), which pull the point
  // back along the normal space and leave the smoothing mostly alone.
  int corrections = 3;
  double correction_damping = 1e-2;
  // Chord corrections (simplified Newton): after a correction's factorization, the next
  // ones reuse it with the new residuals (no Jacobian, no QR) as long as each lowers the
  // violation to at most `chord_rate` of the one before; one that does not is undone and
  // a full correction (a new Jacobian and QR) is taken from there. They do not count
  // against `corrections`; at most `max_chord_steps` per factorization. 0: off.
  double chord_rate = 0.25;
  int max_chord_steps = 20;
  // The corrections stop once the violation is at most this (scaled). Measured on HL-20:
  // the rounding floor is ~1e-11, where further full corrections only wander (each a
  // Jacobian and a QR); the homotopy's tolerances are 1e-6. 0: none.
  double converged_violation = 1e-10;
  // The objective state's final value held by the steps and corrections (the V(T)
  // bound stays where the homotopy left it). Off: it moves with the minimum-norm
  // correction (the homotopy's SQP finish, which keeps a step only if V(T)
  // fell).
  bool hold_objective = true;
};

struct SmoothingStepRecord {
  double damping = 0;
  double before = 0, predicted = 0, after = 0;  // S at x, of the linear model, after
  double corrected = 0;   // S after the corrections (before the polish)
  double max_defect = 0;  // the largest scaled constraint violation after the step...
  double corrected_defect = 0;  // ... and after the corrections
  std::string violation_where;  // the row of max_defect
  int corrections = 0;          // kept
  double linear_residual = 0;   // max |J_A d - b_A| and |d_obj| (scaled): how held A is
  double step_norm = 0;         // |d|_inf, scaled
  int active_rows = 0;  // rows held in the last pass (the objective's not counted)
  int initially_active_inequalities = 0, active_inequalities = 0;  // first, last pass
  int added = 0;          // inequality rows that joined A
  int passes = 0;         // least-squares solves
  int clipped = 0;        // components still clipped to a bound of their variable
  bool feasible = false;  // after the polish
  bool accepted = false;
  double seconds = 0;  // the linear step (active set, factorization), not the polish
};

struct NullSpaceSmoothingOutcome {
  std::vector<SmoothingStepRecord> steps;
  double initial = 0, final = 0;  // S at the start and at the returned point
  int accepted = 0;
  // The chatter (issue 14 item 3): every state's and control's total variation at the
  // start and at the returned point.
  std::vector<QuantityVariation> variation_before, variation_after;
  // A step that could not be computed (its linear algebra threw) ends the stage at the
  // last accepted point; this says why ("" when none did).
  std::string stopped_by;
};

// S: the sum of squares of the smoothing rows of `quantities` (all when empty), at the
// point the probe's parameter blocks hold. The probe has its smoothing weight at 1.
double SmoothingMeasure(const Transcription& probe,
                        const std::vector<std::string>& quantities);

// The largest violation of a constraint row of the probe (scaled): |r| of equalities,
// the distance past its bound of an inequality.
double ActiveViolation(const Transcription& probe, const ProblemSpec& spec,
                       const VariableLayout& layout, std::string* where = nullptr);

// Computes the step at the point `layout` holds and moves it there (each component
// clipped to its bounds). `probe`: constraint_functions = true, smoothing weight 1.
// Without `with_smoothing`, the step is a Gauss-Newton correction onto A.
SmoothingStepRecord TakeNullSpaceSmoothingStep(const Transcription& probe,
                                               const ProblemSpec& spec,
                                               const VariableLayout& layout,
                                               const NullSpaceSmoothingSettings& settings,
                                               double damping,
                                               bool with_smoothing = true);

// Gauss-Newton corrections onto the active constraints from the point the layout holds
// (TakeNullSpaceSmoothingStep without the smoothing rows, damping
// settings.correction_damping, the objective state's final value held), at most
// `max_corrections`, each kept only if it lowers ActiveViolation; one that does not is
// tried again at half its length, up to `backtracks` times, before the corrections stop.
// Between full corrections, chord corrections (settings.chord_rate) reuse the last
// factorization while they converge at that rate.
// The probe needs constraint_functions = true; smoothing rows are not used. Near the
// constraints each correction is a Newton step of the minimum-norm projection, so the
// violation falls quadratically (measured on HL-20: 2.7 to 7e-12 in 5,
// docs/objective-step.md).
struct CorrectionOutcome {
  double before = 0, after = 0;  // ActiveViolation at the start and at the end
  int tried = 0;                 // corrections computed, full and chord
  int kept = 0;
  int factorizations = 0;  // full corrections (each a Jacobian and a QR)
  int chord_kept = 0;      // chord corrections kept
  std::string stopped_by;  // a correction whose linear algebra threw ("" if none)
};
CorrectionOutcome CorrectOntoActiveConstraints(const Transcription& probe,
                                               const ProblemSpec& spec,
                                               VariableLayout* layout,
                                               const NullSpaceSmoothingSettings& settings,
                                               int max_corrections, int backtracks);

// The stage. `polish` runs the homotopy's Levenberg-Marquardt polish from the point the
// layout holds and says whether it ended feasible; `stop` is polled between steps.
// Returns with the layout at the last accepted point (the starting one if none was).
template <class Problem>
NullSpaceSmoothingOutcome RunNullSpaceSmoothing(
    const Problem& problem, const CrossGridMap& map, VariableLayout* layout,
    const NullSpaceSmoothingSettings& settings, const std::function<bool()>& polish,
    const std::function<bool()>& stop) {
  double one = 1;
  TranscriptionOptions options;
  options.constraint_functions = true;
  options.smoothing_weight = &one;
  const Transcription probe = BuildTranscription(problem, map, layout, options);
  NullSpaceSmoothingOutcome out;
  out.initial = out.final = SmoothingMeasure(probe, settings.quantities);
  out.variation_before = TotalVariations(problem.spec(), *layout);
  double* values = layout->state(0, 0);
  const int n = layout->num_parameters();
  std::vector<double> saved(values, values + n);
  double damping = settings.initial_damping;
  for (int k = 0; k < settings.max_steps && !(stop && stop()); ++k) {
    saved.assign(values, values + n);
    SmoothingStepRecord r;
    try {
      r = TakeNullSpaceSmoothingStep(probe, problem.spec(), *layout, settings, damping);
    } catch (const std::exception& e) {
      std::copy(saved.begin(), saved.end(), values);
      out.stopped_by = "step " + std::to_string(k + 1) + ": " + e.what();
      break;
    }
    r.before = out.final;
    r.max_defect = ActiveViolation(probe, problem.spec(), *layout, &r.violation_where);
    // A correction is kept only if it lowers the violation (measured: from the larger
    // steps Gauss-Newton diverged, 19 -> 1.4e3 on HL-20 12/48).
    const CorrectionOutcome c = CorrectOntoActiveConstraints(
        probe, problem.spec(), layout, settings, settings.corrections, 0);
    r.corrected_defect = c.after;
    r.corrections = c.kept;
    r.corrected = SmoothingMeasure(probe, settings.quantities);
    r.feasible = polish();
    r.after = SmoothingMeasure(probe, settings.quantities);
    r.accepted = r.feasible && r.after < (1 - settings.min_decrease) * out.final &&
                 !(stop && stop());
    if (r.accepted) {
      out.final = r.after;
      ++out.accepted;
      damping *= settings.damping_decrease;
    } else {
      std::copy(saved.begin(), saved.end(), values);
      damping *= settings.damping_increase;
    }
    out.steps.push_back(r);
  }
  out.variation_after = TotalVariations(problem.spec(), *layout);
  return out;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_SMOOTHING_STEP_H_
