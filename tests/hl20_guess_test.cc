#include "problems/hl20/hl20_guess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "problems/hl20/hl20_problem_file.h"
#include "problems/hl20/hl20_solve.h"

namespace ttc::hl20 {
namespace {

Hl20Setup PaperSetup() {
  return ReadHl20ProblemFile(std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json");
}

// The boundary value of `state` at an end, from the problem's conditions.
double Fixed(const std::vector<FixedState>& conditions, int state) {
  for (const FixedState& f : conditions)
    if (f.state == state) return f.value;
  ADD_FAILURE() << "state " << state << " is not fixed";
  return 0;
}

struct Variant {
  double psi0_deg, psif_deg, dphi_deg, dlambda_deg;
};

class TrackGuessTest : public ::testing::TestWithParam<Variant> {};

// Each end meets the boundary conditions, the heading stays inside its bounds, the
// flight path is downward to gamma 0 at touchdown, and the attitude's body rates are
// inside their +-5 deg/s bounds: a start the first stage need not tear apart.
TEST_P(TrackGuessTest, MeetsBoundaryConditionsAndBounds) {
  Hl20Setup setup = PaperSetup();
  ProblemSpec& spec = setup.problem.mutable_spec();
  const Variant v = GetParam();
  for (FixedState& f : spec.initial_conditions)
    if (f.state == kPsi) f.value = v.psi0_deg * kRadPerDeg;
  for (FixedState& f : spec.final_conditions) {
    if (f.state == kPsi) f.value = v.psif_deg * kRadPerDeg;
    if (f.state == kPhi) f.value += v.dphi_deg * kRadPerDeg;
    if (f.state == kLambda) f.value += v.dlambda_deg * kRadPerDeg;
  }
  const std::optional<TrackGuess> track = TrackGuess::Make(setup.guess, spec);
  ASSERT_TRUE(track.has_value());
  double x0[kNumStates], xf[kNumStates];
  track->State(0.0, x0);
  track->State(1.0, xf);
  for (int k : {kPhi, kLambda, kPsi})
    EXPECT_NEAR(x0[k], Fixed(spec.initial_conditions, k), 1e-9) << "state " << k;
  for (int k : {kH, kPhi, kLambda, kPsi})
    EXPECT_NEAR(xf[k], Fixed(spec.final_conditions, k), 1e-9) << "state " << k;
  EXPECT_NEAR(xf[kGamma], 0.0, 1e-9);
  EXPECT_GT(track->final_time(), 30.0);
  const ScalarBounds psi = spec.state(kPsi).bounds, h = spec.state(kH).bounds;
  for (int i = 0; i <= 200; ++i) {
    double x[kNumStates];
    track->State(i / 200.0, x);
    EXPECT_GE(x[kPsi], psi.lower - 1e-12) << "tau " << i / 200.0;
    EXPECT_LE(x[kPsi], psi.upper + 1e-12) << "tau " << i / 200.0;
    EXPECT_GE(x[kH], h.lower);
    EXPECT_LE(x[kH], h.upper);
    EXPECT_LE(x[kGamma], 1e-12);
    for (int k = kWx; k <= kWz; ++k)
      EXPECT_LE(std::abs(x[k]), 5.0 * kRadPerDeg)
          << "state " << k << " tau " << i / 200.0;
  }
}

INSTANTIATE_TEST_SUITE_P(Family, TrackGuessTest,
                         ::testing::Values(Variant{0, 90, 0, 0}, Variant{0, 0, 0, 0},
                                           Variant{0, 30, 0, 0}, Variant{30, 90, 0, 0},
                                           Variant{0, 180, 0.05, -0.05},
                                           Variant{60, 0, -0.05, 0.05}));

// With the paper's boundary values the linear guess is unchanged by them.
TEST(WithBoundaryValuesTest, ReplacesOnlyFixedEnds) {
  Hl20Setup setup = PaperSetup();
  ProblemSpec& spec = setup.problem.mutable_spec();
  for (FixedState& f : spec.final_conditions)
    if (f.state == kPsi) f.value = 0.0;
  const Hl20Guess g = WithBoundaryValues(setup.guess, spec);
  EXPECT_EQ(g.final[kPsi], 0.0);
  EXPECT_EQ(g.initial[kH], setup.guess.initial[kH]);  // h(0) is free: the guess's own
  EXPECT_EQ(g.final[kV], setup.guess.final[kV]);
}

// A final heading of 0 deg with the guess section still saying 90: the first stage from
// the linear guess stalls on 3/12 within 150 iterations, and the staged solve restarts
// from the track guess, whose own first stage the progress names, and reaches a
// feasible point.
TEST(TrackGuessSolve, FallbackStartWhenTheLinearGuessStalls) {
  Hl20Setup setup = PaperSetup();
  for (FixedState& f : setup.problem.mutable_spec().final_conditions)
    if (f.state == kPsi) f.value = 0.0;
  setup.scheme = TwoTimescaleScheme(2, 3, 4);
  StagedProblem<Hl20Problem> p = MakeStagedProblem(setup);
  ASSERT_EQ(p.alternatives.size(), 1u);
  HomotopySettings settings;
  settings.feasibility_iterations = 150;
  settings.max_steps = 2;
  std::vector<std::string> stages;
  const StagedSolution s =
      SolveStaged(p, nullptr, settings, [&](const HomotopyStep& step) {
        stages.push_back(step.stage + (step.feasible ? " feasible" : " not feasible"));
      });
  ASSERT_GE(stages.size(), 3u);
  EXPECT_EQ(stages[0], "feasibility not feasible");
  EXPECT_EQ(stages[1], "track guess feasibility feasible");
  EXPECT_EQ(stages[2], "seeded feasible");
  EXPECT_TRUE(s.result.feasible);
  EXPECT_NE(s.result.message.find("restarted from the track guess"), std::string::npos)
      << s.result.message;
}

}  // namespace
}  // namespace ttc::hl20
