// The block prefetcher: with 2 evaluation threads the HL-20 transcription evaluates bit
// for bit as with 1, a Ceres solve takes the same path to the same bits, and a block
// asked at other values than the parameter blocks hold answers for those values.
#include "src/transcription/block_prefetch.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "src/solve/solver_options.h"
#include "tests/hl20_transcription.h"

namespace ttc {
namespace {

using Setup = Hl20Transcription;

std::unique_ptr<Setup> MakeSetup(int threads, unsigned seed) {
  TranscriptionOptions options;
  options.evaluation_threads = threads;
  return MakeHl20Transcription(TwoTimescaleScheme(2, 3, 4), seed, options);
}

TEST(BlockPrefetch, TwoThreadsEvaluateBitForBitAsOne) {
  auto one = MakeSetup(1, 5);
  auto two = MakeSetup(2, 5);
  EXPECT_EQ(one->transcription.prefetcher, nullptr);
  ASSERT_NE(two->transcription.prefetcher, nullptr);
  EXPECT_EQ(two->transcription.prefetcher->threads(), 2);
  for (const bool with_jacobian : {false, true}) {
    std::vector<double> r1, r2;
    ceres::CRSMatrix j1, j2;
    one->transcription.problem->Evaluate({}, nullptr, &r1, nullptr,
                                         with_jacobian ? &j1 : nullptr);
    two->transcription.problem->Evaluate({}, nullptr, &r2, nullptr,
                                         with_jacobian ? &j2 : nullptr);
    EXPECT_GT(r1.size(), 500u);
    EXPECT_EQ(BitDifferences(r1, r2), 0) << with_jacobian;
    if (with_jacobian) {
      EXPECT_EQ(j1.rows, j2.rows);
      EXPECT_EQ(j1.cols, j2.cols);
      EXPECT_EQ(BitDifferences(j1.values, j2.values), 0);
    }
  }
  // Every wrapped block was served from a prefetch: none evaluated itself.
  const BlockPrefetcher::Stats stats = two->transcription.prefetcher->stats();
  EXPECT_GT(stats.copied, 0);
  EXPECT_GT(stats.prefetches, 0);
  EXPECT_EQ(stats.evaluated, 0);
}

TEST(BlockPrefetch, ABlockAskedAtOtherValuesAnswersForThem) {
  auto two = MakeSetup(2, 7);
  auto reference = MakeSetup(1, 7);
  ceres::Problem& problem = *two->transcription.problem;
  ceres::Problem& plain = *reference->transcription.problem;
  // Prefetch at the layout's point.
  std::vector<double> residuals;
  problem.Evaluate({}, nullptr, &residuals, nullptr, nullptr);
  std::vector<ceres::ResidualBlockId> blocks, plain_blocks;
  problem.GetResidualBlocks(&blocks);
  plain.GetResidualBlocks(&plain_blocks);
  ASSERT_EQ(blocks.size(), plain_blocks.size());
  int checked = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(blocks[b]);
    const ceres::CostFunction* plain_cost =
        plain.GetCostFunctionForResidualBlock(plain_blocks[b]);
    std::vector<double*> parameters;
    problem.GetParameterBlocksForResidualBlock(blocks[b], &parameters);
    if (parameters.size() < 3) continue;  // the bounds: not wrapped
    // The same block at values moved off the parameter blocks', in copies.
    std::vector<std::vector<double>> moved;
    std::vector<const double*> pointers;
    for (size_t i = 0; i < parameters.size(); ++i) {
      const int size = cost->parameter_block_sizes()[i];
      moved.emplace_back(parameters[i], parameters[i] + size);
      for (double& v : moved.back()) v *= 1 + 1e-3;
    }
    for (const std::vector<double>& m : moved) pointers.push_back(m.data());
    std::vector<double> got(cost->num_residuals()), want(cost->num_residuals());
    ASSERT_TRUE(cost->Evaluate(pointers.data(), got.data(), nullptr));
    ASSERT_TRUE(plain_cost->Evaluate(pointers.data(), want.data(), nullptr));
    EXPECT_EQ(BitDifferences(got, want), 0) << b;
    ++checked;
  }
  EXPECT_GT(checked, 10);
  EXPECT_EQ(two->transcription.prefetcher->stats().evaluated, checked);
}

TEST(BlockPrefetch, ACeresSolveTakesTheSamePathToTheSameBits) {
  auto one = MakeSetup(1, 11);
  auto two = MakeSetup(2, 11);
  SolverSettings settings;
  settings.max_iterations = 30;
  const ceres::Solver::Options options = MakeSolverOptions(settings);
  ceres::Solver::Summary s1, s2;
  ceres::Solve(options, one->transcription.problem.get(), &s1);
  ceres::Solve(options, two->transcription.problem.get(), &s2);
  EXPECT_LT(s1.final_cost, s1.initial_cost);
  ASSERT_EQ(s1.iterations.size(), s2.iterations.size());
  for (size_t k = 0; k < s1.iterations.size(); ++k)
    EXPECT_EQ(s1.iterations[k].cost, s2.iterations[k].cost) << k;
  const int n = one->layout->num_parameters();
  const std::vector<double> x1(one->layout->state(0, 0), one->layout->state(0, 0) + n);
  const std::vector<double> x2(two->layout->state(0, 0), two->layout->state(0, 0) + n);
  EXPECT_EQ(BitDifferences(x1, x2), 0);
  EXPECT_GT(two->transcription.prefetcher->stats().prefetches, 30);
}

}  // namespace
}  // namespace ttc
