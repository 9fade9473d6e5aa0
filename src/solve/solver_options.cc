#include "src/solve/solver_options.h"

#include <dlfcn.h>

#include "src/solve/suitesparse_memory.h"

namespace ttc {

void LimitLinearAlgebraThreads(int threads) {
  if (threads != 1) return;
  // Looked up rather than linked: ttc itself is not built with OpenMP, and linking the
  // runtime directly would tie it to the OpenMP that CHOLMOD happens to use. Once per
  // process: every homotopy stage builds its options.
  using SetMaxActiveLevels = void (*)(int);
  static const auto set_max_active_levels = reinterpret_cast<SetMaxActiveLevels>(
      dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  if (set_max_active_levels != nullptr) set_max_active_levels(0);
}

int CompletedIterations(const ceres::Solver::Summary& summary) {
  return summary.iterations.empty() ? 0 : static_cast<int>(summary.iterations.size()) - 1;
}

ceres::Solver::Options MakeSolverOptions(const SolverSettings& settings) {
  LimitLinearAlgebraThreads(settings.threads);
  // The reference links src/solve/suitesparse_memory.cc into every program that solves,
  // and with it the aligned SuiteSparse memory it installs before main.
  static const bool suitesparse_aligned = SuiteSparseMemoryIsAligned();
  (void)suitesparse_aligned;
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.use_nonmonotonic_steps = settings.nonmonotonic_steps;
  o.max_consecutive_nonmonotonic_steps = 20;
  o.initial_trust_region_radius = settings.initial_trust_region_radius;
  o.max_trust_region_radius = settings.max_trust_region_radius;
  o.max_num_iterations = settings.max_iterations;
  o.num_threads = settings.threads;
  // Convergence is decided by the residuals themselves (FeasibilityCallback), not by
  // Ceres' relative tolerances, which stop early on a plateau of a hinge problem.
  o.function_tolerance = 1e-30;
  o.gradient_tolerance = 1e-30;
  o.parameter_tolerance = 1e-30;
  o.minimizer_progress_to_stdout = settings.progress_to_stdout;
  o.logging_type =
      o.minimizer_progress_to_stdout ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  return o;
}

}  // namespace ttc
