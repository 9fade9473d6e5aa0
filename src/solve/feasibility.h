// Feasibility of a transcription's current point, decided by evaluating every residual
// block (never from Ceres' termination type), with the worst entry of each kind by name.
#ifndef TTC_SRC_SOLVE_FEASIBILITY_H_
#define TTC_SRC_SOLVE_FEASIBILITY_H_

#include <ceres/ceres.h>

#include <string>
#include <vector>

#include "src/transcription/transcription.h"

namespace ttc {

struct Worst {
  double value = 0;  // scaled (defects) or in the quantity's own units (constraints)
  std::string where;
};

struct FeasibilityReport {
  Worst defect;                    // scaled, residuals/collocation_residuals.h
  Worst path;                      // own units (rad, rad/s, 1)
  Worst terminal;                  // own units (m/s)
  Worst bound;                     // own units (m, rad, m/s, ...)
  Worst objective_bound;           // homotopy target, own units
  double max_scaled_residual = 0;  // constraint rows only
  double cost = 0;                 // 0.5 sum of squares of the constraint rows
  double smoothing_cost = 0;       // the same of the "smoothing" rows (not constraints)
  bool feasible(double defect_tolerance, double violation_tolerance) const {
    return defect.value <= defect_tolerance && path.value <= violation_tolerance &&
           terminal.value <= violation_tolerance && bound.value <= violation_tolerance;
  }
  // Feasible and within the homotopy's current bound on the objective.
  bool feasible_under_bound(double defect_tolerance, double violation_tolerance) const {
    return feasible(defect_tolerance, violation_tolerance) &&
           objective_bound.value <= violation_tolerance;
  }
  // The kind with the largest value over its tolerance, as "terminal 3.2e-06 at
  // terminal/0:h_tf" (for a feasible point, the one nearest its tolerance). Says which
  // row keeps a point infeasible, where the cost alone cannot.
  std::string WorstViolation(double defect_tolerance, double violation_tolerance) const;
};

// The residuals of one labelled block at the transcription's current point. A block
// that does not evaluate, or a row that is not a number, holds nothing: its rows are
// +inf, so that every check counts them infinitely violated (a NaN would compare false
// with every tolerance and slip past).
std::vector<double> EvaluateRows(const Transcription& t, const ResidualLabel& label);

// Constraint violations are reported in their own units (scaled residual x row scale).
FeasibilityReport CheckFeasibility(const Transcription& t);

// Stops a solve as soon as FeasibilityReport::feasible holds at these tolerances, the
// objective bound included: the same test the caller applies afterwards, so a step ends
// when it is good enough rather than when every scaled row is tiny.
class FeasibleStopCallback : public ceres::IterationCallback {
 public:
  FeasibleStopCallback(const Transcription& t, double defect_tolerance,
                       double violation_tolerance);
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override;

 private:
  const Transcription& t_;
  double defect_tolerance_, violation_tolerance_;
  double cost_threshold_ =
      0;  // 0.5 sum of squared row tolerances: necessary for feasible
};

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_FEASIBILITY_H_
