// The shared local-derivative cache: its keys and bounds, and that the HL-20
// transcription's residuals and Jacobian are bit for bit those of the uncached code.
#include "src/transcription/local_derivative_cache.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <thread>

#include "tests/hl20_transcription.h"

namespace ttc {
namespace {

using Function = LocalDerivativeCache::Function;

TEST(LocalDerivativeCache, FindsOnlyTheExactKey) {
  LocalDerivativeCache cache(100);
  const double in[3] = {1.0, 0.0, -2.5};
  EXPECT_EQ(cache.Find(Function::kRates, in, 3), nullptr);
  cache.Insert(Function::kRates, in, 3, {7.0}, {1.0, 2.0, 3.0});
  const auto found = cache.Find(Function::kRates, in, 3);
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->value, std::vector<double>{7.0});
  EXPECT_EQ(found->jacobian, (std::vector<double>{1.0, 2.0, 3.0}));
  // Another function, a signed zero, one ulp, fewer inputs: all different keys.
  EXPECT_EQ(cache.Find(Function::kPathConstraints, in, 3), nullptr);
  const double negative_zero[3] = {1.0, -0.0, -2.5};
  EXPECT_EQ(cache.Find(Function::kRates, negative_zero, 3), nullptr);
  const double next[3] = {std::nextafter(1.0, 2.0), 0.0, -2.5};
  EXPECT_EQ(cache.Find(Function::kRates, next, 3), nullptr);
  EXPECT_EQ(cache.Find(Function::kRates, in, 2), nullptr);
  const LocalDerivativeCache::Stats s = cache.stats();
  EXPECT_EQ(s.hits, 1u);
  EXPECT_EQ(s.misses, 5u);
}

TEST(LocalDerivativeCache, NewEvaluationPointClearsAndSizeStaysBounded) {
  LocalDerivativeCache cache(64);
  for (int i = 0; i < 10000; ++i) {
    const double in[2] = {double(i), 1.0};
    cache.Insert(Function::kRates, in, 2, {double(i)}, {0.0, 0.0});
    ASSERT_LE(cache.size(), 64 + 16);  // one shard's rounding each
  }
  EXPECT_GT(cache.stats().clears, 0u);
  EXPECT_GT(cache.size(), 0);
  cache.PrepareForEvaluation(true, /*new_evaluation_point=*/false);
  EXPECT_GT(cache.size(), 0);
  cache.PrepareForEvaluation(true, /*new_evaluation_point=*/true);
  EXPECT_EQ(cache.size(), 0);
}

TEST(LocalDerivativeCache, ConcurrentReadersAndWritersAgree) {
  LocalDerivativeCache cache(200);
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&cache, &wrong, t] {
      for (int i = 0; i < 20000; ++i) {
        const int key = (i * 7 + t) % 500;
        const double in[1] = {double(key)};
        auto e = cache.Find(Function::kRates, in, 1);
        if (e == nullptr) e = cache.Insert(Function::kRates, in, 1, {2.0 * key}, {1.0});
        if (e->value[0] != 2.0 * key) ++wrong;
        if (i % 5000 == 0) cache.Clear();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
}

// --- The HL-20 transcription with the cache on and off ----------------------------

using Setup = Hl20Transcription;

std::unique_ptr<Setup> MakeSetup(const Scheme& scheme) {
  return MakeHl20Transcription(scheme);
}

void Perturb(Setup* s, unsigned seed) {
  PerturbByScales(s->problem.spec(), seed, s->layout.get());
}

struct Evaluation {
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
};

Evaluation Evaluate(Setup* s, bool cached, int threads) {
  s->transcription.local_derivatives->set_enabled(cached);
  Evaluation e;
  ceres::Problem::EvaluateOptions options;
  options.num_threads = threads;
  s->transcription.problem->Evaluate(options, nullptr, &e.residuals, nullptr,
                                     &e.jacobian);
  s->transcription.local_derivatives->set_enabled(true);
  return e;
}

void ExpectIdentical(const Evaluation& expected, const Evaluation& actual,
                     const std::string& what) {
  EXPECT_EQ(BitDifferences(expected.residuals, actual.residuals), 0) << what;
  EXPECT_EQ(expected.jacobian.num_rows, actual.jacobian.num_rows) << what;
  EXPECT_EQ(expected.jacobian.num_cols, actual.jacobian.num_cols) << what;
  EXPECT_EQ(expected.jacobian.rows, actual.jacobian.rows) << what;
  EXPECT_EQ(expected.jacobian.cols, actual.jacobian.cols) << what;
  EXPECT_EQ(BitDifferences(expected.jacobian.values, actual.jacobian.values), 0) << what;
}

// min_hits_per_miss: how much sharing the scheme allows (a two-timescale mesh reads
// each fine point from many more blocks than the standard one).
void CheckScheme(const Scheme& scheme, double min_hits_per_miss) {
  auto s = MakeSetup(scheme);
  for (const bool perturbed : {false, true}) {
    if (perturbed) Perturb(s.get(), 3);
    const std::string where =
        scheme.Describe() + (perturbed ? " at a perturbed point" : " at the guess");
    const Evaluation reference = Evaluate(s.get(), /*cached=*/false, 1);
    const LocalDerivativeCache::Stats before =
        s->transcription.local_derivatives->stats();
    EXPECT_GT(reference.jacobian.values.size(), 100000u);
    for (int threads : {1, 2}) {
      const Evaluation cached = Evaluate(s.get(), /*cached=*/true, threads);
      ExpectIdentical(reference, cached,
                      where + ", " + std::to_string(threads) + " thread(s)");
    }
    // The cache did serve the repeated rate and path evaluations.
    const LocalDerivativeCache::Stats after = s->transcription.local_derivatives->stats();
    const double hits = double(after.hits - before.hits),
                 misses = double(after.misses - before.misses);
    EXPECT_GT(misses, 0) << where;
    EXPECT_GT(hits, min_hits_per_miss * misses) << where;
    std::printf("%s: %.0f hits, %.0f misses per evaluation\n", where.c_str(), hits / 2,
                misses / 2);
  }
}

TEST(LocalDerivativeCache, JacobianBitIdenticalTwoTimescale) {
  CheckScheme(TwoTimescaleScheme(2, 12, 4), 2.0);
}

TEST(LocalDerivativeCache, JacobianBitIdenticalStandard) {
  CheckScheme(StandardScheme(2, 48), 0.9);
}

// Direct CostFunction::Evaluate calls (no evaluation callback, as an outside NLP back
// end makes them) at a new point, with the previous point's entries still cached, give
// what the uncached code gives at that point.
TEST(LocalDerivativeCache, DirectEvaluateAfterAPointChangeWithoutCallback) {
  auto s = MakeSetup(TwoTimescaleScheme(2, 12, 4));
  Evaluate(s.get(), /*cached=*/true, 1);  // fills the cache at the guess
  ASSERT_GT(s->transcription.local_derivatives->size(), 0);
  Perturb(s.get(), 5);
  ceres::Problem& p = *s->transcription.problem;
  int compared = 0;
  for (const ResidualLabel& label : s->transcription.residuals) {
    if (label.kind != "defect" && label.kind != "path") continue;
    const ceres::CostFunction* cost = p.GetCostFunctionForResidualBlock(label.id);
    std::vector<double*> blocks;
    p.GetParameterBlocksForResidualBlock(label.id, &blocks);
    const int rows = cost->num_residuals();
    const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
    auto run = [&](bool cached, std::vector<double>* out) {
      s->transcription.local_derivatives->set_enabled(cached);
      std::vector<std::vector<double>> jacobians;
      std::vector<double*> pointers;
      for (int32_t size : sizes) jacobians.emplace_back(rows * size);
      for (auto& j : jacobians) pointers.push_back(j.data());
      out->assign(rows, 0.0);
      cost->Evaluate(blocks.data(), out->data(), pointers.data());
      for (const auto& j : jacobians) out->insert(out->end(), j.begin(), j.end());
      s->transcription.local_derivatives->set_enabled(true);
    };
    std::vector<double> uncached, cached, again;
    run(false, &uncached);
    run(true, &cached);
    run(true, &again);  // now served from entries of this point
    EXPECT_EQ(BitDifferences(uncached, cached), 0) << label.Name();
    EXPECT_EQ(BitDifferences(uncached, again), 0) << label.Name();
    ++compared;
  }
  EXPECT_GT(compared, 200);
}

}  // namespace
}  // namespace ttc
