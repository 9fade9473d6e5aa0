// Cost of evaluating the HL-20 transcription at its initial guess: residuals alone and
// residuals with the Jacobian, per scheme. Run with
//   ./build/bench/transcription_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only
// and read the medians; the residual-only line is the baseline of the same run.
#include <benchmark/benchmark.h>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/scheme.h"
#include "src/transcription.h"

namespace {

struct Setup {
  ttc::hl20::Hl20Problem problem;
  std::unique_ptr<ttc::VariableLayout> layout;
  std::unique_ptr<ttc::CrossGridMap> map;
  ttc::Transcription transcription;
  explicit Setup(const ttc::Scheme& scheme) {
    layout = ttc::MakeLayout(problem.spec(), scheme);
    map = ttc::MakeCrossGridMap(*layout);
    ttc::hl20::FillGuess(ttc::hl20::Hl20Guess{}, layout.get());
    ttc::ApplyBoundaryConditions(problem.spec(), layout.get());
    transcription = ttc::BuildTranscription(problem, *map, layout.get(), {});
  }
};

ttc::Scheme SchemeOf(const benchmark::State& state) {
  const int slow = static_cast<int>(state.range(0)),
            ratio = static_cast<int>(state.range(1));
  return ttc::TwoTimescaleScheme(2, slow, ratio);
}

void BM_Residuals(benchmark::State& state) {
  Setup s(SchemeOf(state));
  std::vector<double> r;
  for (auto _ : state) {
    s.transcription.problem->Evaluate({}, nullptr, &r, nullptr, nullptr);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["residuals"] = static_cast<double>(r.size());
}

void BM_Jacobian(benchmark::State& state) {
  Setup s(SchemeOf(state));
  std::vector<double> r;
  ceres::CRSMatrix jacobian;
  for (auto _ : state) {
    s.transcription.problem->Evaluate({}, nullptr, &r, nullptr, &jacobian);
    benchmark::DoNotOptimize(jacobian.values.data());
  }
  state.counters["stored_entries"] = static_cast<double>(jacobian.values.size());
}

// (segments of the translational grid, ratio): standard 48, the paper's 12/48, 24/96.
#define TTC_SCHEMES \
  ->Args({48, 1})->Args({12, 4})->Args({24, 4})->Unit(benchmark::kMillisecond)
BENCHMARK(BM_Residuals) TTC_SCHEMES;
BENCHMARK(BM_Jacobian) TTC_SCHEMES;

}  // namespace

BENCHMARK_MAIN();
