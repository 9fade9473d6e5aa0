#include "src/solve/solver_options.h"

#include <ceres/ceres.h>
#include <dirent.h>
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <vector>

namespace ttc {
namespace {

// Threads of this process, from /proc/self/task.
int ThreadsOfThisProcess() {
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return -1;
  int threads = 0;
  while (const dirent* entry = readdir(dir)) {
    if (entry->d_name[0] != '.') ++threads;
  }
  closedir(dir);
  return threads;
}

// r_i = x_i - x_{i+1} - s (couples the neighbours) and r = x_i * s - 1: a banded system
// with one column (s) in every row, like the final time in a transcription, so that
// CHOLMOD's analysis picks its supernodal factorization.
struct ChainResidual {
  template <typename T>
  bool operator()(const T* x, const T* y, const T* s, T* r) const {
    for (int k = 0; k < kWidth; ++k) {
      r[k] = x[k] - y[(k + 1) % kWidth] - s[0];
      r[kWidth + k] = x[k] * s[0] - T(1.0 + 0.01 * k);
    }
    return true;
  }
  static constexpr int kWidth = 48;
};

// r = sqrt(x) - 1: not a number at x < 0.
struct RootResidual {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = sqrt(x[0]) - 1.0;
    return true;
  }
};

// A solve that cannot evaluate its start took no iterations (Ceres lists none, not even
// iteration 0); one that starts well counts its steps, not its start.
TEST(SolverOptions, CompletedIterationsOfASolveThatFailsAtItsStartIsZero) {
  for (const double start : {-1.0, 4.0}) {
    double x = start;
    ceres::Problem problem;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RootResidual, 1, 1>(new RootResidual), nullptr,
        &x);
    SolverSettings settings;
    settings.max_iterations = 3;
    ceres::Solver::Summary summary;
    ceres::Solve(MakeSolverOptions(settings), &problem, &summary);
    if (start < 0) {
      EXPECT_TRUE(summary.iterations.empty());
      EXPECT_EQ(CompletedIterations(summary), 0);
    } else {
      ASSERT_FALSE(summary.iterations.empty());
      EXPECT_EQ(CompletedIterations(summary),
                static_cast<int>(summary.iterations.size()) - 1);
      EXPECT_GT(CompletedIterations(summary), 0);
    }
  }
}

TEST(SolverOptions, OneThreadLeavesNoLinearAlgebraThreadsBehind) {
  using SetOrGet = int (*)();
  const auto get_levels =
      reinterpret_cast<SetOrGet>(dlsym(RTLD_DEFAULT, "omp_get_max_active_levels"));
  if (get_levels == nullptr) GTEST_SKIP() << "no OpenMP runtime in this process";
  ASSERT_EQ(ThreadsOfThisProcess(), 1);

  constexpr int kBlocks = 200;
  constexpr int kWidth = ChainResidual::kWidth;
  std::vector<double> x(kBlocks * kWidth, 0.5);
  double s = 0.7;
  ceres::Problem problem;
  for (int b = 0; b + 1 < kBlocks; ++b) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ChainResidual, 2 * kWidth, kWidth, kWidth, 1>(
            new ChainResidual),
        nullptr, &x[b * kWidth], &x[(b + 1) * kWidth], &s);
  }
  SolverSettings settings;
  settings.max_iterations = 5;
  const ceres::Solver::Options options = MakeSolverOptions(settings);
  EXPECT_EQ(get_levels(), 0);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_GT(summary.num_successful_steps + summary.num_unsuccessful_steps, 0)
      << summary.FullReport();
  EXPECT_EQ(ThreadsOfThisProcess(), 1) << "the factorization started threads of its own";
}

}  // namespace
}  // namespace ttc
