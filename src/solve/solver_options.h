// Ceres options for every solve of the program, built in one place (ceres-notes.md,
// and what was measured here: see README "Solving").
#ifndef TTC_SRC_SOLVE_SOLVER_OPTIONS_H_
#define TTC_SRC_SOLVE_SOLVER_OPTIONS_H_

#include <ceres/ceres.h>

namespace ttc {

struct SolverSettings {
  int max_iterations = 400;
  int threads = 1;
  bool progress_to_stdout = false;
  bool nonmonotonic_steps = true;
  double initial_trust_region_radius = 1e2;
  // Ceres' default cap (1e16) lets LM become undamped Gauss-Newton on a rank-deficient
  // J^T J (more parameters than active rows): warm-started homotopy steps then jumped
  // between cost 1e-11 and 1e-6 for 400 iterations. Capped at 1e10 they end in ~50
  // (README "Solving"); 1e6 was too tight for the first stage from the guess.
  double max_trust_region_radius = 1e10;
};

// Levenberg-Marquardt on SPARSE_NORMAL_CHOLESKY, with non-monotonic steps: on the HL-20
// problem the monotonic variant stalled at cost ~0.5 near touchdown (hinge kinks) where
// this one reached 1e-20 from the same guess.
ceres::Solver::Options MakeSolverOptions(const SolverSettings& settings);

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_SOLVER_OPTIONS_H_
