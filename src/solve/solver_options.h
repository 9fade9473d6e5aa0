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
// Also limits the linear algebra's own threads to settings.threads (see
// LimitLinearAlgebraThreads).
ceres::Solver::Options MakeSolverOptions(const SolverSettings& settings);

// The iterations a solve took. Ceres lists iteration 0 (the start) in
// summary.iterations, so this is its size less one; but a solve whose evaluation fails
// at the start lists none, and that is 0 iterations, not -1.
int CompletedIterations(const ceres::Solver::Summary& summary);

// CHOLMOD's supernodal factorization (Debian's SuiteSparse 5, built with OpenMP) opens a
// team of 4 threads on every factorization whatever OMP_NUM_THREADS says; on this 2-core
// machine their wake-ups cost 10% of a fixed 12/48 solve idle (docs/sparsity.md). With
// threads == 1 this makes every OpenMP region of the process inactive (OpenMP's
// max-active-levels 0: a team of one), which CHOLMOD's regions, plain data-parallel
// loops, compute the same way. A process-wide setting; nothing happens where the
// process has no OpenMP runtime loaded, or for threads > 1.
void LimitLinearAlgebraThreads(int threads);

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_SOLVER_OPTIONS_H_
