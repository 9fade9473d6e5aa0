// Cost of one TM-4302 evaluation and of one 6DOF right-hand side, in double and Jet.
#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include "aero/tm4302.h"
#include "problems/hl20/dynamics.h"

namespace {

void BM_BodyCoefficientsDouble(benchmark::State& state) {
  const std::array<double, ttc::aero::kNumSurfaces> d = {-10, -10, 20, 20, 5, -3, 2};
  double alpha = 12.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(alpha);
    auto c = ttc::aero::BodyCoefficients(alpha, 1.5, d);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_BodyCoefficientsDouble);

void BM_StateRatesDouble(benchmark::State& state) {
  const ttc::hl20::Vehicle vehicle;
  double x[13] = {3000, 0.35, 0.35, 150, -0.1, 0.5, 0.01,
                  0.02, 0.01, 0.05, 0.1, 0.2,  0.97};
  double u[7] = {-0.2, -0.2, 0.3, 0.3, 0.05, 0.0, 0.01};
  double f[13];
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    ttc::hl20::StateRates(vehicle, x, u, f);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_StateRatesDouble);

// With Jets of width N: 20 is the states and controls alone, 24 the width of the
// transcription's local Jets (the states, controls and time, rounded up).
template <int N>
void BM_StateRatesJet(benchmark::State& state) {
  using J = ceres::Jet<double, N>;
  const ttc::hl20::Vehicle vehicle;
  const double x0[13] = {3000, 0.35, 0.35, 150, -0.1, 0.5, 0.01,
                         0.02, 0.01, 0.05, 0.1, 0.2,  0.97};
  const double u0[7] = {-0.2, -0.2, 0.3, 0.3, 0.05, 0.0, 0.01};
  J x[13], u[7], f[13];
  for (int i = 0; i < 13; ++i) x[i] = J(x0[i], i);
  for (int i = 0; i < 7; ++i) u[i] = J(u0[i], 13 + i);
  for (auto _ : state) {
    ttc::hl20::StateRates(vehicle, x, u, f);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK_TEMPLATE(BM_StateRatesJet, 20);
BENCHMARK_TEMPLATE(BM_StateRatesJet, 24);

// The aero model alone as the dynamics call it inside a 24-wide local Jet (13 states,
// 7 controls and the transcription's extra inputs): alpha and beta carry a derivative
// over the states, each deflection over its own control.
void BM_BodyCoefficientsJet24(benchmark::State& state) {
  using J = ceres::Jet<double, 24>;
  J alpha(12.3, 0), beta(1.5, 1);
  for (int k = 2; k < 13; ++k) {
    alpha.v[k] = 0.1 * k;
    beta.v[k] = -0.05 * k;
  }
  const double d0[7] = {-10, -10, 20, 20, 5, -3, 2};
  std::array<J, ttc::aero::kNumSurfaces> d;
  for (int i = 0; i < 7; ++i) d[i] = J(d0[i], 13 + i);
  ttc::aero::BodyRates<J> rates{J(0.01, 6), J(0.02, 7), J(0.01, 8), J(150, 3), 4.2, 8.6};
  for (auto _ : state) {
    benchmark::DoNotOptimize(alpha);
    auto c = ttc::aero::BodyCoefficients(alpha, beta, d, &rates);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_BodyCoefficientsJet24);

}  // namespace

BENCHMARK_MAIN();
