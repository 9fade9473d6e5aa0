// Independent checks of a collocated trajectory (issue 5), generic over a problem type
// (src/transcription/problem_spec.h):
//  - every defect and constraint re-evaluated by the transcription's own residual
//    blocks, the worst of each kind and group by name;
//  - the equations of motion propagated from the trajectory's initial state under its
//    control history (model.md section 6: the quartic through the five control points
//    of the enclosing coarse segment) by Boost.Odeint's Runge-Kutta-Fehlberg 7(8), and
//    compared with the collocated states at every node of each group;
//  - path constraints on a dense grid between the collocation points, with the
//    transcription's own interpolants (each group's segment quintic, the control
//    quartic);
//  - a local error estimate per segment of every group (EstimateLocalError).
//  - on the same dense grid, the quantities the problem declares its model valid for
//    (ProblemSpec::model_validity, e.g. an aerodynamic database's alpha and beta
//    range): the largest excursion outside each range;
//  - the total variation of every state over its nodes and every control over its
//    control points (src/check/smoothness.h), a measure of chatter.
#ifndef TTC_SRC_CHECK_VERIFY_H_
#define TTC_SRC_CHECK_VERIFY_H_

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "src/check/smoothness.h"
#include "src/check/stiffness.h"
#include "src/solve/feasibility.h"
#include "src/transcription/collocation_weights.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/problem_spec.h"
#include "src/transcription/trajectory_evaluator.h"
#include "src/transcription/transcription.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

// The trajectory the transcription represents, at any time t in [0, T]: each group's
// states from its own segment quintic (p and p' = f at its three nodes), controls from
// the quartic through the five control points of the enclosing coarsest segment.
template <class Problem>
class CollocatedTrajectory {
 public:
  CollocatedTrajectory(const Problem& problem, const CrossGridMap& map,
                       const VariableLayout& layout);

  double final_time() const { return *layout_.final_time(); }
  int num_states() const { return num_states_; }
  std::vector<double> State(double t) const;
  std::vector<double> Control(double t) const;
  // Group g's states at its node n, and the full state's rates there.
  const double* NodeState(int g, int n) const { return layout_.state(g, n); }
  double NodeTime(int g, int n) const {
    return layout_.grid(g).node_tau[n] * final_time();
  }

 private:
  const CrossGridMap& map_;
  const VariableLayout& layout_;
  int num_states_ = 0;
  std::vector<int> first_state_;
  // node_rates_[g][n]: group g's part of f at its node n.
  std::vector<std::vector<std::vector<double>>> node_rates_;
};

struct StateError {
  std::string name;
  double max_si = 0, max_scaled = 0, t_of_max = 0;
  double touchdown_si = 0, touchdown_scaled = 0;  // propagated minus collocated at T
};

struct PropagationOptions {
  double relative_tolerance = 1e-10;
  double absolute_tolerance = 1e-10;
  int points_per_segment = 20;  // output grid on each finest segment (even)
  // Comparison points of the local error estimate in each segment of each group.
  int local_error_points = 16;
  // MeasurePerturbationGrowth's initial perturbation, a fraction of each state's scale.
  double perturbation = 1e-7;
};

struct PropagationReport {
  std::string integrator = "runge_kutta_fehlberg78 (Boost.Odeint, controlled)";
  PropagationOptions options;
  int steps = 0;
  std::vector<StateError> states;  // full state order
  double max_scaled = 0;           // over all states and nodes
  std::string worst_state;
  double worst_t = 0;
  // Largest scaled error over the states with a node at each finest-grid node, in time
  // order: how the difference grows.
  std::vector<double> node_t, node_max_scaled;
  // The last node time up to which every scaled error is at most `limit`.
  double WithinUntil(double limit) const;
  // Local accuracy, apart from how the dynamics amplify differences over time: the
  // propagation restarted from the collocated state at the start of each finest
  // segment, compared at its end; the largest scaled difference and where.
  double segment_max_scaled = 0;
  std::string segment_worst_state;
  int segment_worst = 0;
  // The propagated trajectory on the output grid, for plots.
  std::vector<double> t;
  std::vector<std::vector<double>> x;
};

// How the dynamics amplify a small difference over the horizon, under the solution's own
// controls (issue 14 item 5): the whole-horizon propagation repeated from the initial
// state with one state moved by `relative` (PropagationOptions::perturbation) of its
// scale, for every state in turn, and compared with the unmoved propagation at every
// output time. Growth is the largest scaled difference divided by `relative`: how far a
// local error of e at t = 0 would be carried (e x growth), while the difference stays
// small enough to be linear.
struct PerturbationGrowthReport {
  double relative = 1e-7;
  struct PerState {
    std::string perturbed;     // the state moved at t = 0
    double growth_at_end = 0;  // at T, the largest over the responding states
    double max_growth = 0;     // over the horizon
    std::string responding;    // the state with max_growth
  };
  std::vector<PerState> states;  // full state order
  // Over all perturbed states: the largest growth at each output time.
  std::vector<double> t, growth;
  double max_growth = 0;  // over the horizon and the perturbed states
  std::string worst_perturbed, worst_responding;
  // The first output time at which the growth reaches `factor` (infinity if never).
  double TimeToReach(double factor) const;
};

// Local error estimate (issue 14): each segment of every group restarted from the
// collocated state at its start and integrated across it under the control history,
// compared with the collocated interpolants at points inside it. Group g's segment is
// charged with group g's states only.
struct SegmentLocalError {
  double t_start = 0, t_end = 0;
  // The estimate: only group g's states are integrated, the other groups' taken from
  // their own interpolants, so it is this group's own discretization error.
  double max_scaled = 0;
  std::string worst_state;
  double t_of_max = 0;
  // Every state integrated from the collocated full state, group g's compared: adds
  // what the other groups' own errors do to this group over the segment.
  double full_state_max_scaled = 0;
  std::string full_state_worst_state;
};

struct GroupLocalError {
  std::string name;
  std::vector<SegmentLocalError> segments;  // in time order
  double max_scaled = 0, median_scaled = 0, full_state_max_scaled = 0;
  int worst_segment = 0;
};

struct LocalErrorReport {
  int points_per_segment = 0;           // comparison points per segment, its end included
  std::vector<GroupLocalError> groups;  // coarse to fine
  double max_scaled = 0, full_state_max_scaled = 0;
  int worst_group = 0, worst_segment = 0;
  std::string worst_state;
  // The `count` largest estimates over every group's segments, largest first, as
  // (group, segment).
  std::vector<std::pair<int, int>> WorstSegments(int count) const;
};

struct PathPointViolation {
  std::string constraint;
  double violation = 0;  // own units
  double scaled = 0;     // violation / the constraint's scale
  double t = 0;
  int segment = 0;  // of the finest grid
};

struct DensePathReport {
  int points_per_segment = 0;
  int points = 0;
  std::vector<PathPointViolation> per_constraint;
  PathPointViolation worst;  // largest scaled violation
};

// One model_validity quantity over the dense check points: the values seen, and the
// largest excursion outside its range (0 when inside everywhere) and where.
struct RangeExcursion {
  std::string quantity, source;
  ScalarBounds range;
  double min = kUnbounded, max = -kUnbounded;  // over the points
  double excursion = 0;  // own units, beyond the nearer end of the range
  double value = 0;      // the quantity at the largest excursion
  double t = 0;
  int segment = 0;  // of the finest grid
};

struct ModelRangeReport {
  int points = 0;
  std::vector<RangeExcursion> per_quantity;  // in the order of spec().model_validity
  double max_excursion = 0;                  // over all quantities, own units
};

// Worst residual of one (kind, group): scaled, and in the quantity's own units.
struct ResidualWorst {
  std::string kind, group;
  double scaled = 0, own_units = 0;
  std::string where;  // label/row, e.g. defect/rotational/17:wy@a
};

struct VerifyTolerances {
  double defect = 1e-6;       // scaled defect (rate error / scale), as `solve`
  double violation = 1e-6;    // path, terminal, bound violations at the points, own units
  double dense_path = 1e-2;   // dense path violation / the constraint's scale
  double propagation = 1e-2;  // |propagated - collocated| / the state's scale
  // The whole-horizon propagation is reported, and gates only when asked: an open-loop
  // unstable vehicle amplifies any local error over the horizon. Measured on the HL-20
  // (docs/local-error.md): a 57/245 refined solution with every segment's local error
  // below 1e-4 is within 1e-2 only up to t = 13.8 s of 113 s, and 27 scales off at the
  // end, so the gate cannot be met by accuracy alone.
  bool gate_propagation = false;
  double local_error = 1e-4;  // local error estimate / the state's scale
  // Excursion outside a model validity range, in the quantity's own units. Zero: any
  // point outside fails, however small (a solution there uses the model's extrapolation).
  double model_range = 0.0;
};

struct VerifyReport {
  VerifyTolerances tolerances;
  FeasibilityReport feasibility;
  std::vector<ResidualWorst> residuals;
  PropagationReport propagation;
  DensePathReport dense_path;
  LocalErrorReport local_error;
  ModelRangeReport model_range;
  // Reported, not a check: why the whole-horizon propagation does not gate by default.
  PerturbationGrowthReport perturbation_growth;
  // How much each state and control chatters (src/check/smoothness.h); reported, not a
  // check with a tolerance.
  std::vector<QuantityVariation> variation;
  // Reported, not a check: the eigenvalues of each group's Jacobian block times its
  // segment lengths (src/check/stiffness.h, docs/stiffness.md).
  StiffnessReport stiffness;
  // Names of the checks that are not within their tolerance.
  std::vector<std::string> Failures() const;
  bool ok() const { return Failures().empty(); }
};

std::vector<ResidualWorst> WorstResiduals(const Transcription& t);
nlohmann::json ToJson(const VerifyReport& report);
nlohmann::json ToJson(const LocalErrorReport& report);
// Human-readable report, several lines.
std::string Describe(const VerifyReport& report);
// Each group's maximum and median, and the `worst` largest segments.
std::string Describe(const LocalErrorReport& report, int worst = 5);

// Integrates f from x0 on `times` (increasing), controls from `control(t)`; x[k] at
// times[k]. Returns the integrator's step count.
template <class Rates, class Control>
int PropagateOn(const Rates& rates, const Control& control, std::vector<double> x0,
                const std::vector<double>& times, const PropagationOptions& options,
                std::vector<std::vector<double>>* x);

template <class Problem>
PropagationReport Propagate(const Problem& problem, const CrossGridMap& map,
                            const VariableLayout& layout,
                            const PropagationOptions& options = {});

// Every state moved in turn at t = 0; see PerturbationGrowthReport.
template <class Problem>
PerturbationGrowthReport MeasurePerturbationGrowth(
    const Problem& problem, const CrossGridMap& map, const VariableLayout& layout,
    const PropagationOptions& options = {});

// The local error estimate; the integrator's tolerances and the number of comparison
// points come from `options`.
template <class Problem>
LocalErrorReport EstimateLocalError(const Problem& problem, const CrossGridMap& map,
                                    const VariableLayout& layout,
                                    const PropagationOptions& options = {});

// EstimateStiffness (stiffness.h) along the collocated trajectory of `layout`.
template <class Problem>
StiffnessReport EstimateStiffness(const Problem& problem, const CrossGridMap& map,
                                  const VariableLayout& layout);

template <class Problem>
DensePathReport CheckDensePath(const Problem& problem, const CrossGridMap& map,
                               const VariableLayout& layout, int points_per_segment);

// All four checks; the layout holds the trajectory (LoadIntoLayout).
// Every spec().model_validity quantity at the dense points of CheckDensePath. Throws
// std::logic_error when the spec declares ranges the problem cannot evaluate (it has no
// ModelValidityQuantities).
template <class Problem>
ModelRangeReport CheckModelRange(const Problem& problem, const CrossGridMap& map,
                                 const VariableLayout& layout, int points_per_segment);

// All the checks; the layout holds the trajectory (LoadIntoLayout).
template <class Problem>
VerifyReport Verify(const Problem& problem, const CrossGridMap& map,
                    VariableLayout* layout, const VerifyTolerances& tolerances,
                    const PropagationOptions& options = {});

}  // namespace ttc

#include "src/check/verify_impl.h"

#endif  // TTC_SRC_CHECK_VERIFY_H_
