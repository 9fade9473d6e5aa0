// The same transcription as an NLP for IPOPT (coinor-libipopt-dev, MUMPS):
//   min  x_obj(T) / scale_obj
//   s.t. defect rows = 0, lower / scale <= path and terminal rows <= upper / scale,
//        variable bounds as IPOPT bounds,
// with the residual blocks of BuildTranscription(constraint_functions = true,
// kCeresBounds) as the constraint functions: each block's CostFunction::Evaluate gives
// its rows and its dense Jacobian block, scattered into one fixed sparse pattern. The
// Hessian of the Lagrangian is IPOPT's limited-memory quasi-Newton, or (kExact) the
// block-by-block Hessian of lambda . rows, by central differences of each block's exact
// Jacobian. Variables are scaled by ParameterScales (IPOPT user scaling), rows are
// scaled already.
#ifndef TTC_SRC_SOLVE_IPOPT_SOLVER_H_
#define TTC_SRC_SOLVE_IPOPT_SOLVER_H_

#include <functional>
#include <string>
#include <vector>

#include "src/transcription/problem_spec.h"
#include "src/transcription/transcription.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

enum class IpoptHessian {
  kLimitedMemory,  // IPOPT's L-BFGS (hessian_approximation limited-memory)
  // The exact sparsity (each block's free columns x its free columns), the values by
  // central differences of the block's autodiff Jacobian: 2 Jacobians of a block per
  // column it touches, with steps of cbrt(eps) times the column's scale.
  kExact,
};

struct IpoptSettings {
  IpoptHessian hessian = IpoptHessian::kLimitedMemory;
  int max_iterations = 3000;
  double tolerance = 1e-8;  // IPOPT `tol` (scaled NLP)
  // `constr_viol_tol` on the scaled rows: 1e-7 keeps the point inside the homotopy's
  // acceptance (1e-6 scaled defect, 1e-6 own units) with a margin.
  double constraint_tolerance = 1e-7;
  // Starting from a converged point: barrier parameter and bound push small, so that
  // IPOPT does not first move the point away from where it is.
  bool warm = false;
  // With `warm`: IPOPT's `mu_init` (monotone barrier). 1e-6 for a start that is not a
  // KKT point; WarmStartBarrier (src/check/multipliers.h) picks a start's own.
  double warm_mu_init = 1e-6;
  // With `warm`, when > 0: the barrier mu_init, instead of WarmStartBarrier's rule.
  double warm_mu_fixed = 0;
  // IPOPT `mu_target` when > 0: it converges to the barrier problem's solution for that
  // mu, an interior point whose active inequalities sit about mu / z inside their
  // bounds, as any interior-point optimum does at a finite mu (tests of the certificate).
  double mu_target = 0;
  int print_level = 0;  // IPOPT's own log on stdout (5 = one line per iteration)
  // IPOPT's log (print level 5) also to this file, when not empty.
  std::string output_file;
  // IPOPT's derivative checker at the start point (derivative_test): first-order with
  // the limited-memory Hessian, second-order with kExact; its verdict is in the log.
  bool derivative_test = false;
  // A primal-dual start (warm_start_init_point yes) when not empty: the constraint
  // rows' multipliers (IPOPT's row order: the transcription's defect, path, terminal
  // rows) and the variables' lower and upper bound multipliers (>= 0, one per free
  // column), in IPOPT's convention grad f + J^T lambda - z_L + z_U = 0 with f the
  // scaled objective; IpoptDualStart (src/check/multipliers.h) makes them.
  std::vector<double> start_lambda, start_z_lower, start_z_upper;
  // SolveStagedWithIpopt from a start point: fill the start_* multipliers with the
  // least-squares estimate at that point (EstimateMultipliers, the estimate a solution
  // file's `multipliers` section carries, recomputed there with the path, terminal and
  // bound rows that section leaves out).
  bool start_duals_from_estimate = false;
  // Polled every iteration (signals, and the command line's time limit).
  std::function<bool()> stop_requested;
};

struct IpoptOutcome {
  std::string status;        // IPOPT's return status, e.g. "Solve_Succeeded"
  bool succeeded = false;    // Solve_Succeeded or Solved_To_Acceptable_Level
  bool interrupted = false;  // stopped by stop_requested
  int iterations = 0;
  int jacobian_evaluations = 0;
  int hessian_evaluations = 0;
  double hessian_seconds = 0;  // spent in the Hessian (kExact)
  double objective = 0;        // x_obj(T) in its own units at the returned point
  double seconds = 0;
  long rows = 0, cols = 0, jacobian_nonzeros = 0;
  long hessian_nonzeros = 0;  // lower triangle (kExact), 0 for limited-memory
};

// `t` must come from BuildTranscription(problem, map, layout, {kCeresBounds,
// constraint_functions = true}); `layout` holds the start on entry and IPOPT's last
// point on return (whatever the status: check it). Throws std::invalid_argument on a
// transcription of the wrong kind.
IpoptOutcome SolveWithIpopt(const Transcription& t, const ProblemSpec& spec,
                            VariableLayout* layout, const IpoptSettings& settings);

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_IPOPT_SOLVER_H_
