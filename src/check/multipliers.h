// Lagrange multiplier estimates at a returned point, and the first-order measures
// (stationarity of the Lagrangian, complementarity) they give.
//
// The NLP (the same one IPOPT solves, src/solve/ipopt_solver.h), in the problem's
// scaling: variables y = x / s_x (ParameterScales), objective f = x_obj(T) / s_obj,
//   min f(y)  s.t.  defect rows = 0,  lower / scale <= path, terminal rows <= upper /
//   scale,  bounds of the variables,
// with every row the scaled constraint function of a probe transcription
// (TranscriptionOptions::constraint_functions, kHingeResiduals, so bounds are rows too).
// Lagrangian L = f + sum_i lambda_i c_i(y); at a KKT point lambda_i >= 0 on a row at
// its upper bound, <= 0 at its lower bound, 0 off its bounds, free on equalities.
//
// Estimate: the active set A (equalities, and inequalities within `active_tolerance` of
// a bound, scaled units) and the linear least squares
//   min_lambda || grad_y f + J_A(y)^T lambda ||_2
// solved through the augmented system [I J_A^T; J_A -delta I] by CHOLMOD's LDL' (the
// normal equations J_A J_A^T would square the condition number and are dense: every
// defect depends on the free final time), or by SuiteSparseQR of J_A^T (rank-
// revealing; dense R for the same reason, so only for small meshes). Signs: every active
// inequality whose multiplier came out with the wrong sign is dropped from A and the
// least squares solved again, until none is wrong-signed (A only shrinks, so this ends).
//
// Figures (dimensionless, in the scaling above):
//   stationarity    = || grad_y f + J^T lambda ||_inf / max(1, || grad_y f ||_inf)
//   complementarity = max over inequality rows of |lambda_i| x |distance to the bound
//                     its sign refers to| (scaled units; 0 when every multiplier of a
//                     row off its bound is 0, which the active set guarantees unless the
//                     tolerance admits rows slightly off or past their bound).
// `stationarity_unscaled` is the same residual with the Ceres parameters in their own
// units (metres, radians, seconds) and the objective in its own, for comparison.
//
// Costates: a defect row of state k on segment i is r = (C / h) / (s_k / T_ref)
// (residuals/collocation_residuals.h). For a trajectory with f != xdot, C / h is a
// weighted sum of (f - xdot) over the segment, weights summing to 1/2; the sum of the
// two rows a + b has the five-point Gauss-Lobatto weights (1, 49/9, 64/9, 49/9, 1) / 20
// summing to 1, i.e. the segment mean of f - xdot. Writing lambda_a r_a + lambda_b r_b
// = (lambda_a + lambda_b) / 2 (r_a + r_b) + (lambda_a - lambda_b) / 2 (r_a - r_b) and
// matching the first term to the continuous Lagrangian's (1 / s_obj) int p_k (f_k -
// xdot_k) dt over the segment gives the segment's mean costate
//   p_k(segment i) = s_obj (lambda_a + lambda_b) / (2 row_scale h),  row_scale = s_k /
//   T_ref,
// placed at the segment centre, in the Pontryagin convention H = p . f,
// pdot = -dH/dx, p(T) = d x_obj(T) / dx(T). Rows a and b one by one are not costates:
// measured, they straddle it by O(h) with opposite signs. Measured orders
// (tests/multipliers_test.cc, a linear-quadratic problem with closed-form costates):
// 2 on one rate; on two rates the fast group's estimates alternate about the costate
// by O(h) (order 1) through the slow group's quadrature, and their mean over each slow
// segment converges at order 2.
#ifndef TTC_SRC_CHECK_MULTIPLIERS_H_
#define TTC_SRC_CHECK_MULTIPLIERS_H_

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "src/transcription/problem_spec.h"
#include "src/transcription/transcription.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

enum class MultiplierSolver {
  kAugmentedLdlt,  // CHOLMOD LDL' of [I A; A^T -delta I], A = J_A^T: scales with the mesh
  kSparseQr,       // SuiteSparseQR of A, rank-revealing: the free time's dense row of A
                   // makes R dense, minutes from ~50/200 segments on
};

struct MultiplierOptions {
  // An inequality row within this of a bound (scaled units; negative slack, i.e. a
  // violation, included) is active: the homotopy accepts 1e-6 violations in own units.
  double active_tolerance = 1e-6;
  // When above active_tolerance: the estimate is made again with the tolerance 10,
  // 100, ... times larger, up to this, and the one of the smallest first-order error
  // max(stationarity, complementarity) kept (the smaller tolerance on a tie). An
  // interior-point optimum leaves its active inequalities about mu / z inside their
  // bounds (IPOPT's smoothed HL-20 6/24 optimum: 1e-6-1e-4 scaled), which a fixed 1e-6
  // counts inactive: stationarity 7.6e-4 there, 4.1e-8 at 1e-4. Complementarity charges
  // each row so admitted for its distance to the bound, so a larger tolerance cannot
  // hide a row that is really off its bound.
  double max_active_tolerance = 0;
  // A multiplier of the wrong sign smaller than this (in |lambda|) is set to 0 rather
  // than dropped with its row.
  double sign_tolerance = 1e-12;
  int max_passes = 100;
  // Off: every active row is kept whatever its multiplier's sign (one least squares):
  // the tangent space of the whole active set, for steps that must stay on it.
  bool drop_wrong_sign = true;
  MultiplierSolver solver = MultiplierSolver::kAugmentedLdlt;
  // delta of the augmented system (scaled units), before the refinement steps.
  double regularization = 1e-10;
};

// The multipliers of one residual block's rows.
struct BlockMultipliers {
  std::string kind;  // defect, path, terminal, bound
  std::string group;
  int index = 0;
  std::vector<std::string> rows;
  std::vector<double> lambda;  // one per row, of the scaled row, objective / s_obj
  std::vector<int> active;  // per row: 0 inactive, -1 at lower, +1 at upper, 2 equality
};

// The tangent space of an estimate's final active set at its point: P v, v less its
// least-squares component in the range of J_A^T (scaled variables), by the estimate's
// own factorization of the augmented system, so J_A P v = 0 to rounding. For the
// homotopy's second-order steps (src/solve/tangent_step.h).
class TangentProjector {
 public:
  struct Factor;
  explicit TangentProjector(std::shared_ptr<const Factor> factor)
      : factor_(std::move(factor)) {}
  std::vector<double> Project(const std::vector<double>& v) const;

 private:
  std::shared_ptr<const Factor> factor_;
};

// The certificate's options (`ttc solve`'s and `ttc verify`'s optimality section, the
// duals of an IPOPT warm start): active tolerances 1e-6 to 1e-3, the best kept.
MultiplierOptions CertificateMultiplierOptions();

struct MultiplierEstimate {
  std::vector<BlockMultipliers>
      blocks;                      // constraint blocks, in the transcription's order
  double stationarity = 0;         // scaled, see above
  std::string stationarity_where;  // the column of the largest entry
  double stationarity_unscaled = 0;
  double complementarity = 0;
  double objective_gradient_norm = 0;  // || grad_y f ||_inf
  int rows = 0, columns = 0;
  int active_rows = 0;          // in the final least squares
  int active_inequalities = 0;  // of those, inequalities
  int dropped_wrong_sign = 0;   // active inequalities dropped for their sign
  int passes = 0;               // least-squares solves
  int rank = 0;  // SuiteSparseQR's numerical rank of J_A^T; -1 with the augmented solve
  double active_tolerance = 0;  // the one this estimate used
  // Each active tolerance tried (MultiplierOptions::max_active_tolerance) and its
  // first-order error, in order.
  std::vector<std::pair<double, double>> tolerances_tried;
  double first_order_error() const { return std::max(stationarity, complementarity); }
  double seconds = 0;  // all the tolerances tried
  std::string method;
  // Per free column of the Jacobian (layout order): where its value lives, its scale
  // s_x and bounds (own units), and the stationarity residual g + J^T lambda (scaled).
  // Its negative is the objective gradient projected on the tangent space of the final
  // active set: the least-squares residual is orthogonal to the columns of J_A^T, so
  // J_A (g + J_A^T lambda) = 0 (src/solve/tangent_step.h moves along it).
  struct Column {
    double* value = nullptr;
    double scale = 1, lower = 0, upper = 0;
  };
  std::vector<Column> column_refs;
  int objective_column = -1;  // in column_refs: the objective state's final value
  std::vector<double> stationarity_residual;
  // Every constraint row's multiplier, flat in the probe's row order (0 off the active
  // set), and the final active set's tangent space (null with kSparseQr).
  std::vector<double> row_lambda;
  std::shared_ptr<const TangentProjector> tangent_space;
};

// `probe` must come from BuildTranscription(problem, map, layout, {kHingeResiduals,
// constraint_functions = true}) on `layout`, which holds the point. Throws
// std::invalid_argument on a transcription of another kind or a problem without an
// objective.
MultiplierEstimate EstimateMultipliers(const Transcription& probe,
                                       const ProblemSpec& spec,
                                       const VariableLayout& layout,
                                       const MultiplierOptions& options = {});

// Builds the probe and estimates (the layout is read, not changed).
template <class Problem>
MultiplierEstimate EstimateMultipliersAt(const Problem& problem, const CrossGridMap& map,
                                         VariableLayout* layout,
                                         const MultiplierOptions& options = {}) {
  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  Transcription probe = BuildTranscription(problem, map, layout, probe_options);
  return EstimateMultipliers(probe, problem.spec(), *layout, options);
}

// grad_y f + J(y)^T lambda over the estimate's columns (scaled, as
// stationarity_residual) at the point the probe's parameter blocks hold now, with the
// estimate's multipliers (row_lambda) and column scales held: differenced, it gives the
// Hessian of the Lagrangian along a direction. `probe` is the estimate's kind of probe.
std::vector<double> LagrangianGradientAt(const Transcription& probe,
                                         const ProblemSpec& spec,
                                         const MultiplierEstimate& estimate);

// Whether a residual block of this kind (ResidualLabel::kind) holds constraint rows: the
// rows, in the probe's order, that the estimates and ActiveConstraints cover.
bool IsConstraintKind(const std::string& kind);

// The constraint rows of the probe at the point, linearized in the scaled variables
// y = x / s_x (the same columns, rows and active set as EstimateMultipliers before any
// row is dropped for its multiplier's sign): the Jacobian J (CRS), each row's value and
// bounds (scaled), and which rows are active (2 equality, +1 at upper, -1 at lower, 0
// off; within `active_tolerance`). For steps that must keep the active set
// (src/solve/smoothing_step.h).
struct ActiveConstraints {
  std::vector<MultiplierEstimate::Column> columns;  // free columns, layout order
  int objective_column = -1;  // the objective state's final value, -1 when not free
  int rows = 0;
  std::vector<int> row_start, column;  // CRS: row r's entries are [row_start[r], +1)
  std::vector<double> value;
  std::vector<double> residual, lower, upper;
  std::vector<int> active;
  std::vector<std::string> names;  // block name and row, for messages
};
// Without `with_jacobian` the rows' values only (row_start, column and value empty).
ActiveConstraints ActiveConstraintsAt(const Transcription& probe, const ProblemSpec& spec,
                                      const VariableLayout& layout,
                                      double active_tolerance, bool with_jacobian = true);

// Costate estimates of one state group at its collocation points (two per segment).
struct GroupCostates {
  std::string group;
  std::vector<std::string> states;
  std::vector<double> t;               // collocation times, increasing
  std::vector<std::vector<double>> p;  // p[point][state], own units (objective / state)
};
std::vector<GroupCostates> CostatesFromMultipliers(const MultiplierEstimate& m,
                                                   const ProblemSpec& spec,
                                                   const VariableLayout& layout);

// The solution file's optional sections (shared/docs/solution-format.md).
nlohmann::json MultipliersSectionJson(const MultiplierEstimate& m,
                                      const std::vector<GroupCostates>& costates);
nlohmann::json OptimalitySectionJson(const MultiplierEstimate& m,
                                     const MultiplierOptions& options);
// A primal-dual start for IPOPT (IpoptSettings::start_*): the rows' multipliers of the
// defect, path and terminal blocks in order, and the bound rows' as bound multipliers
// in IPOPT's variables (z_U = lambda / s_x for lambda > 0, z_L = -lambda / s_x for
// lambda < 0, one per free column).
struct IpoptDuals {
  std::vector<double> lambda, z_lower, z_upper;
};
IpoptDuals IpoptDualStart(const MultiplierEstimate& m, const ProblemSpec& spec,
                          const VariableLayout& layout);

// IPOPT's mu_init for a warm start at the point of `m` (IpoptSettings::warm_mu_init):
// tolerance / 10, where IPOPT's monotone barrier ends (tolerance: its `tol`), when the
// point is certified (first-order error at most `certified`); otherwise
// `uncertified_mu` (the setting's default, 1e-6). A larger mu walks IPOPT off an
// optimum first. HL-20 6/24 smoothed, warm with the estimated duals from IPOPT's own
// optimum (complementarity 2.0e-9): 1 iteration from mu 1e-9, 11 from 2e-9, 282 from
// 1e-6 (docs/optimality-chain.md).
double WarmStartBarrier(const MultiplierEstimate& m, double tolerance,
                        double uncertified_mu, double certified = 1e-6);

// One line for people.
std::string DescribeOptimality(const MultiplierEstimate& m);

}  // namespace ttc

#endif  // TTC_SRC_CHECK_MULTIPLIERS_H_
