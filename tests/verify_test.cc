// The verification machinery on the closed-form two-rate oscillator: the propagation
// reproduces the exact solution, a solved transcription propagates to its own nodes,
// and damage (a moved node, a moved control point) shows where it was made.
#include "src/check/verify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "problems/two_rate_oscillator/two_rate_oscillator.h"
#include "src/transcription/scheme.h"
#include "tests/polynomial_problem.h"

namespace ttc {
namespace {

// The oscillator whose model is declared valid only for |y1| <= 1.2: a range `verify`
// checks, not a constraint of the transcription.
class RangedOscillator : public TwoRateOscillator {
 public:
  RangedOscillator() : spec_(TwoRateOscillator::spec()) {
    spec_.model_validity = {{"y1", {-1.2, 1.2}, "a test's range"}};
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void ModelValidityQuantities(const T* x, const T* /*u*/, const T& /*t*/, T* v) const {
    v[0] = x[1];
  }

 private:
  ProblemSpec spec_;
};

// Declares a range but cannot evaluate it.
class RangeWithoutQuantities : public TwoRateOscillator {
 public:
  RangeWithoutQuantities() : spec_(TwoRateOscillator::spec()) {
    spec_.model_validity = {{"y1", {-1.2, 1.2}, "a test's range"}};
  }
  const ProblemSpec& spec() const { return spec_; }

 private:
  ProblemSpec spec_;
};

template <class Problem = TwoRateOscillator>
struct Oscillator {
  Problem problem;
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
};

template <class Problem = TwoRateOscillator>
std::unique_ptr<Oscillator<Problem>> Make(int slow, int ratio) {
  auto o = std::make_unique<Oscillator<Problem>>();
  o->layout = MakeLayout(o->problem.spec(), TwoTimescaleScheme(2, slow, ratio));
  o->map = MakeCrossGridMap(*o->layout);
  *o->layout->final_time() = o->problem.final_time;
  ApplyBoundaryConditions(o->problem.spec(), o->layout.get());
  for (int p = 0; p < o->layout->num_control_points(); ++p)
    o->layout->control(p)[0] = o->problem.u0;
  return o;
}

// The closed form at every node.
template <class Problem>
void SetExact(Oscillator<Problem>* o) {
  for (int g = 0; g < 2; ++g) {
    const int first = o->problem.spec().first_state_of_group(g);
    for (int n = 0; n < o->layout->grid(g).num_nodes(); ++n) {
      double state[4];
      o->problem.Exact(o->layout->grid(g).node_tau[n] * o->problem.final_time, state);
      for (int k = 0; k < o->layout->num_states(g); ++k)
        o->layout->state(g, n)[k] = state[first + k];
    }
  }
}

template <class Problem>
void Solve(Oscillator<Problem>* o) {
  Transcription t = BuildTranscription(o->problem, *o->map, o->layout.get(), {});
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 100;
  options.function_tolerance = options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, t.problem.get(), &summary);
}

TEST(Verify, PropagationOfTheExactSolutionReproducesIt) {
  auto o = Make(8, 4);
  SetExact(o.get());
  const PropagationReport p = Propagate(o->problem, *o->map, *o->layout);
  ASSERT_EQ(p.states.size(), 4u);
  EXPECT_GT(p.steps, 0);
  EXPECT_LT(p.max_scaled, 1e-8) << p.worst_state << " at " << p.worst_t;
  for (const StateError& e : p.states) {
    EXPECT_LT(std::abs(e.touchdown_si), 1e-8) << e.name;
  }
  // The output grid: 20 points per finest segment, ending at T.
  EXPECT_EQ(p.t.size(), 20u * 32 + 1);
  EXPECT_DOUBLE_EQ(p.t.back(), o->problem.final_time);
  double exact[4];
  o->problem.Exact(p.t[333], exact);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(p.x[333][k], exact[k], 1e-8) << k;
}

TEST(Verify, SolvedTranscriptionPropagatesToItsNodesAndPasses) {
  auto o = Make(16, 4);
  Solve(o.get());
  const VerifyReport r = Verify(o->problem, *o->map, o->layout.get(), {});
  EXPECT_LT(r.feasibility.defect.value, 1e-10);
  // The collocated nodes are within the scheme's truncation error of the closed form
  // (transcription_test); the propagation from the same initial state is the closed
  // form to ~1e-10, so propagated - collocated must be exactly that node error.
  std::vector<double> node_error(4, 0.0);
  for (int g = 0; g < 2; ++g) {
    const int first = o->problem.spec().first_state_of_group(g);
    for (int n = 0; n < o->layout->grid(g).num_nodes(); ++n) {
      double exact[4];
      o->problem.Exact(o->layout->grid(g).node_tau[n] * o->problem.final_time, exact);
      for (int k = 0; k < o->layout->num_states(g); ++k) {
        node_error[first + k] =
            std::max(node_error[first + k],
                     std::abs(o->layout->state(g, n)[k] - exact[first + k]));
      }
    }
  }
  for (int k = 0; k < 4; ++k) {
    const StateError& e = r.propagation.states[k];
    EXPECT_NEAR(std::abs(e.max_si), node_error[k], 1e-8) << e.name;
    EXPECT_LT(e.max_scaled, 1e-4) << e.name;  // near zero: the mesh resolves omega
  }
  EXPECT_LT(r.propagation.segment_max_scaled, 1e-4);
  EXPECT_EQ(r.dense_path.points, 20 * 64 + 1);
  EXPECT_EQ(r.dense_path.worst.violation, 0.0);
  EXPECT_TRUE(r.ok()) << Describe(r);
  // The report names every kind it rebuilt.
  std::set<std::string> kinds;
  for (const ResidualWorst& w : r.residuals) kinds.insert(w.kind + "/" + w.group);
  EXPECT_TRUE(kinds.count("defect/slow") && kinds.count("defect/fast") &&
              kinds.count("path/y1^2+y2^2") && kinds.count("terminal/w(T)"))
      << Describe(r);
}

TEST(Verify, MovedNodeIsFlaggedAtItsSegment) {
  auto o = Make(16, 4);
  Solve(o.get());
  // The centre node of fast segment 37 belongs to that segment only.
  o->layout->state(1, 2 * 37 + 1)[1] += 1e-3;
  const VerifyReport r = Verify(o->problem, *o->map, o->layout.get(), {});
  EXPECT_EQ(r.feasibility.defect.where.rfind("defect/fast/37:", 0), 0u)
      << r.feasibility.defect.where;
  EXPECT_FALSE(r.ok());
  for (const ResidualWorst& w : r.residuals) {
    if (w.kind == "defect" && w.group == "fast") {
      EXPECT_EQ(w.where.rfind("defect/fast/37:", 0), 0u) << w.where;
    }
  }
}

TEST(Verify, ControlHistoryDrivesThePropagation) {
  auto o = Make(8, 4);
  SetExact(o.get());
  // A control point in the middle of coarse segment 3: the quartic there carries it.
  o->layout->control(4 * 3 + 2)[0] += 0.5;
  const PropagationReport p = Propagate(o->problem, *o->map, *o->layout);
  EXPECT_GT(p.max_scaled, 1e-3);
  // Before coarse segment 3 the propagation still matches the nodes.
  const double t3 = 3.0 / 8 * o->problem.final_time;
  for (const StateError& e : p.states) {
    if (e.max_scaled > 1e-8) EXPECT_GT(e.t_of_max, t3) << e.name;
  }
}

// The whole-horizon propagation gates only when asked: the same departure is reported
// either way, and is a failure with gate_propagation.
TEST(Verify, WholeHorizonPropagationGatesOnlyWhenAsked) {
  auto o = Make(8, 4);
  SetExact(o.get());
  o->layout->control(4 * 3 + 2)[0] += 0.5;
  VerifyTolerances tolerances;
  const VerifyReport reported = Verify(o->problem, *o->map, o->layout.get(), tolerances);
  EXPECT_GT(reported.propagation.max_scaled, tolerances.propagation);
  const std::vector<std::string> f = reported.Failures();
  EXPECT_EQ(std::find(f.begin(), f.end(), "propagation"), f.end());
  tolerances.gate_propagation = true;
  const VerifyReport gated = Verify(o->problem, *o->map, o->layout.get(), tolerances);
  EXPECT_EQ(gated.propagation.max_scaled, reported.propagation.max_scaled);
  const std::vector<std::string> g = gated.Failures();
  EXPECT_NE(std::find(g.begin(), g.end(), "propagation"), g.end());
}

TEST(Verify, DensePathCheckFindsAViolationInsideItsSegment) {
  auto o = Make(8, 4);
  SetExact(o.get());
  EXPECT_EQ(CheckDensePath(o->problem, *o->map, *o->layout, 20).worst.violation, 0.0);
  // y1^2 + y2^2 must stay in [0.5, 1.5]; push the centre node of fast segment 9 out.
  o->layout->state(1, 2 * 9 + 1)[0] *= 1.5;
  o->layout->state(1, 2 * 9 + 1)[1] *= 1.5;
  const DensePathReport d = CheckDensePath(o->problem, *o->map, *o->layout, 20);
  EXPECT_GT(d.worst.violation, 0.1);
  EXPECT_EQ(d.worst.segment, 9);
  EXPECT_EQ(d.worst.constraint, "y1^2+y2^2");
  EXPECT_GE(d.worst.t, 9.0 / 32 * o->problem.final_time);
  EXPECT_LE(d.worst.t, 10.0 / 32 * o->problem.final_time);
}

TEST(Verify, ModelRangeCheckFindsAnExcursionAtItsPoint) {
  auto o = Make<RangedOscillator>(8, 4);
  SetExact(o.get());
  // |y1| = |cos(omega t)| <= 1: inside everywhere.
  VerifyReport r = Verify(o->problem, *o->map, o->layout.get(), {});
  ASSERT_EQ(r.model_range.per_quantity.size(), 1u);
  EXPECT_EQ(r.model_range.points, 20 * 32 + 1);
  EXPECT_EQ(r.model_range.max_excursion, 0.0);
  EXPECT_GE(r.model_range.per_quantity[0].min, -1.0 - 1e-6);
  EXPECT_LE(r.model_range.per_quantity[0].max, 1.0 + 1e-6);
  EXPECT_GT(r.model_range.per_quantity[0].max, 0.99);
  const auto fails_range = [](const VerifyReport& report) {
    const std::vector<std::string> f = report.Failures();
    return std::find(f.begin(), f.end(), "model validity range") != f.end();
  };
  EXPECT_FALSE(fails_range(r)) << Describe(r);

  // y1 = 1.5 at the end node of fast segment 9, a dense point: 0.3 outside, there.
  const int node = 2 * 10;
  o->layout->state(1, node)[0] = 1.5;
  r = Verify(o->problem, *o->map, o->layout.get(), {});
  const RangeExcursion& e = r.model_range.per_quantity[0];
  EXPECT_EQ(e.quantity, "y1");
  EXPECT_NEAR(e.excursion, 0.3, 1e-9);
  EXPECT_NEAR(e.value, 1.5, 1e-9);
  EXPECT_NEAR(e.t, o->layout->grid(1).node_tau[node] * o->problem.final_time, 1e-12);
  EXPECT_TRUE(e.segment == 9 || e.segment == 10) << e.segment;
  EXPECT_TRUE(fails_range(r)) << Describe(r);
  EXPECT_NE(Describe(r).find("y1 in [-1.2, 1.2]"), std::string::npos) << Describe(r);
  EXPECT_EQ(ToJson(r)["model_range"]["per_quantity"][0]["largest_excursion"],
            e.excursion);
}

TEST(Verify, ModelRangeFailsOnAnyExcursionUnlessToleranceSaysOtherwise) {
  auto o = Make<RangedOscillator>(8, 4);
  SetExact(o.get());
  o->layout->state(1, 2 * 10)[0] = 1.2 + 1e-9;
  VerifyReport r;  // the other checks' reports empty: nothing else fails
  r.model_range = CheckModelRange(o->problem, *o->map, *o->layout, 20);
  EXPECT_NEAR(r.model_range.max_excursion, 1e-9, 1e-12);
  EXPECT_EQ(r.Failures(), std::vector<std::string>{"model validity range"});
  r.tolerances.model_range = 1e-6;
  EXPECT_TRUE(r.ok());
}

TEST(Verify, DeclaredRangeWithoutItsQuantitiesIsAnError) {
  auto o = Make<RangeWithoutQuantities>(4, 2);
  SetExact(o.get());
  EXPECT_THROW(CheckModelRange(o->problem, *o->map, *o->layout, 20), std::logic_error);
  // A problem without ranges has nothing to check.
  auto plain = Make(4, 2);
  SetExact(plain.get());
  const ModelRangeReport none =
      CheckModelRange(plain->problem, *plain->map, *plain->layout, 20);
  EXPECT_TRUE(none.per_quantity.empty());
  EXPECT_EQ(none.max_excursion, 0.0);
}

TEST(Verify, BlownUpPropagationFailsInsteadOfPassing) {
  auto o = Make(4, 2);
  SetExact(o.get());
  o->layout->state(1, 0)[0] = std::numeric_limits<double>::quiet_NaN();
  const PropagationReport p = Propagate(o->problem, *o->map, *o->layout);
  EXPECT_FALSE(p.max_scaled < 1.0);
}

// A node that is not a number fails the residual checks, named, instead of slipping
// past their comparisons (NaN > tolerance is false).
TEST(Verify, NotANumberAtANodeFailsTheResidualsAndIsNamed) {
  auto o = Make(4, 2);
  SetExact(o.get());
  Solve(o.get());
  {
    const VerifyReport clean = Verify(o->problem, *o->map, o->layout.get(), {});
    ASSERT_TRUE(clean.feasibility.feasible(1e-6, 1e-6));
  }
  o->layout->state(1, 3)[0] = std::numeric_limits<double>::quiet_NaN();
  const VerifyReport report = Verify(o->problem, *o->map, o->layout.get(), {});
  EXPECT_FALSE(report.ok());
  const std::vector<std::string> failures = report.Failures();
  EXPECT_NE(std::find(failures.begin(), failures.end(), "defects"), failures.end());
  EXPECT_TRUE(std::isinf(report.feasibility.defect.value));
  bool named = false;
  for (const ResidualWorst& w : report.residuals)
    if (w.kind == "defect" && std::isinf(w.scaled) &&
        w.where.find("defect/" + o->problem.spec().groups[1].name + "/") == 0)
      named = true;
  EXPECT_TRUE(named);
}

// Quintics in time with rates that depend on time alone: every group's interpolant is
// the trajectory itself, so integrating from any segment start reproduces it.
// x' = u + eps y1, w' = x: moving x(0) by d moves x by d and w by d t for all t, and
// moving y1 or y2 moves the oscillator by at most d, x by eps d / omega and w by
// 2 eps d / omega^2. So at T = 2 the growth is T (x moved, w responding), exactly.
TEST(PerturbationGrowth, MatchesTheLinearOscillatorsClosedForm) {
  auto o = Make(8, 4);
  SetExact(o.get());
  const PerturbationGrowthReport g =
      MeasurePerturbationGrowth(o->problem, *o->map, *o->layout);
  ASSERT_EQ(g.states.size(), 4u);
  EXPECT_NEAR(g.max_growth, o->problem.final_time, 1e-5);
  EXPECT_EQ(g.worst_perturbed, "x");
  EXPECT_EQ(g.worst_responding, "w");
  EXPECT_NEAR(g.states[0].growth_at_end, o->problem.final_time, 1e-5);
  EXPECT_NEAR(g.states[3].max_growth, 1.0, 1e-5);  // w moved: only w, by d
  EXPECT_LE(g.states[1].max_growth, 1.0 + 1e-5);   // y1 moved: a rotation of (y1, y2)
  EXPECT_GE(g.states[1].max_growth, 1.0 - 1e-5);
  // x moved: growth max(1, t) (x itself, then w), first 1.5 at t = 1.5 on the output grid.
  EXPECT_NEAR(g.TimeToReach(1.5), 1.5, o->problem.final_time / (20 * 32));
  EXPECT_FALSE(std::isfinite(g.TimeToReach(10.0)));
}

TEST(LocalError, VanishesWhereTheQuinticsAreExact) {
  testing_problems::PolynomialProblem problem;
  auto layout = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  auto map = MakeCrossGridMap(*layout);
  testing_problems::FillExact(problem, 1.7, layout.get());
  const LocalErrorReport r = EstimateLocalError(problem, *map, *layout);
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].segments.size(), 3u);
  EXPECT_EQ(r.groups[1].segments.size(), 12u);
  EXPECT_LT(r.max_scaled, 1e-9) << Describe(r);
  EXPECT_LT(r.full_state_max_scaled, 1e-9) << Describe(r);
  // Segments tile [0, T] at the group's own nodes.
  for (int g = 0; g < 2; ++g) {
    const std::vector<SegmentLocalError>& segments = r.groups[g].segments;
    EXPECT_EQ(segments.front().t_start, 0.0);
    EXPECT_DOUBLE_EQ(segments.back().t_end, 1.7);
    for (size_t i = 0; i < segments.size(); ++i) {
      EXPECT_DOUBLE_EQ(segments[i].t_start, layout->grid(g).node_tau[2 * i] * 1.7);
      if (i > 0) EXPECT_EQ(segments[i].t_start, segments[i - 1].t_end);
    }
  }
}

// Gauss-Lobatto's quintic: halving every segment divides each group's local error by
// about 2^6 (measured 62-64 from 16/4 to 32/4 and on to 64/4).
TEST(LocalError, FallsAtTheSchemesOrderWhenTheMeshIsHalved) {
  auto coarse = Make(16, 4), fine = Make(32, 4);
  Solve(coarse.get());
  Solve(fine.get());
  const LocalErrorReport a =
      EstimateLocalError(coarse->problem, *coarse->map, *coarse->layout);
  const LocalErrorReport b = EstimateLocalError(fine->problem, *fine->map, *fine->layout);
  for (int g = 0; g < 2; ++g) {
    EXPECT_GT(a.groups[g].max_scaled, 1e-8) << g;  // well above the integrator's 1e-10
    const double order = std::log2(a.groups[g].max_scaled / b.groups[g].max_scaled);
    EXPECT_GT(order, 5.0) << a.groups[g].name;
    EXPECT_LT(order, 7.0) << a.groups[g].name;
    const double median_order =
        std::log2(a.groups[g].median_scaled / b.groups[g].median_scaled);
    EXPECT_GT(median_order, 5.0) << a.groups[g].name;
    EXPECT_LT(median_order, 7.0) << a.groups[g].name;
  }
}

// A group's segment interpolant depends on that segment's nodes alone (and their
// rates), so a moved node changes the estimate of its own segment and of the segments
// of other groups whose interpolants it feeds, and nothing else, to the bit.
TEST(LocalError, MovedNodeRaisesItsSegmentAndLeavesTheRest) {
  auto o = Make(16, 4);
  Solve(o.get());
  const LocalErrorReport before = EstimateLocalError(o->problem, *o->map, *o->layout);
  // Fast segment 37 lies in slow segment 9 (fast 36..39).
  o->layout->state(1, 2 * 37 + 1)[1] += 1e-3;
  const LocalErrorReport after = EstimateLocalError(o->problem, *o->map, *o->layout);
  EXPECT_EQ(after.worst_group, 1);
  EXPECT_EQ(after.worst_segment, 37);
  EXPECT_EQ(after.groups[1].worst_segment, 37);
  EXPECT_GT(after.groups[1].segments[37].max_scaled, 1e-4);
  EXPECT_GT(after.groups[1].max_scaled, 100 * before.groups[1].max_scaled);
  for (int i = 0; i < 64; ++i) {
    if (i == 37) continue;
    EXPECT_EQ(after.groups[1].segments[i].max_scaled,
              before.groups[1].segments[i].max_scaled)
        << "fast " << i;
  }
  // The slow state's rate reads y1's interpolant, so slow segment 9 moves a little;
  // the other slow segments not at all.
  for (int i = 0; i < 16; ++i) {
    if (i == 9) continue;
    EXPECT_EQ(after.groups[0].segments[i].max_scaled,
              before.groups[0].segments[i].max_scaled)
        << "slow " << i;
  }
}

TEST(LocalError, MovedSlowNodeIsChargedToItsSlowSegment) {
  auto o = Make(16, 4);
  Solve(o.get());
  const LocalErrorReport before = EstimateLocalError(o->problem, *o->map, *o->layout);
  o->layout->state(0, 2 * 5 + 1)[0] += 1e-3;
  const LocalErrorReport after = EstimateLocalError(o->problem, *o->map, *o->layout);
  EXPECT_EQ(after.groups[0].worst_segment, 5);
  EXPECT_GT(after.groups[0].segments[5].max_scaled, 1e-4);
  for (int i = 0; i < 16; ++i) {
    if (i == 5) continue;
    EXPECT_EQ(after.groups[0].segments[i].max_scaled,
              before.groups[0].segments[i].max_scaled)
        << "slow " << i;
  }
  // w' = x: the fast segments inside slow segment 5 (20..23) read the moved
  // interpolant; the fast estimate elsewhere is unchanged.
  for (int i = 0; i < 64; ++i) {
    if (i >= 20 && i <= 23) continue;
    EXPECT_EQ(after.groups[1].segments[i].max_scaled,
              before.groups[1].segments[i].max_scaled)
        << "fast " << i;
  }
}

TEST(LocalError, VerifyReportsItAndFailsAboveItsTolerance) {
  auto o = Make(16, 4);
  Solve(o.get());
  VerifyTolerances tolerances;
  EXPECT_EQ(tolerances.local_error, 1e-4);
  VerifyReport r = Verify(o->problem, *o->map, o->layout.get(), tolerances);
  EXPECT_TRUE(r.ok()) << Describe(r);  // slow 1.8e-5, fast 1.9e-7
  EXPECT_NE(Describe(r).find("local error estimate"), std::string::npos);
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j["tolerances"]["max_scaled_local_error"].get<double>(), 1e-4);
  EXPECT_EQ(j["local_error"]["groups"].size(), 2u);
  EXPECT_EQ(j["local_error"]["groups"][1]["segments"].size(), 64u);
  EXPECT_EQ(j["local_error"]["max_scaled"].get<double>(), r.local_error.max_scaled);
  EXPECT_EQ(j["local_error"]["worst"]["group"], "slow");

  tolerances.local_error = 1e-6;
  r = Verify(o->problem, *o->map, o->layout.get(), tolerances);
  const std::vector<std::string> failures = r.Failures();
  EXPECT_EQ(failures, std::vector<std::string>{"local error"}) << Describe(r);
  const std::vector<std::pair<int, int>> worst = r.local_error.WorstSegments(3);
  ASSERT_EQ(worst.size(), 3u);
  EXPECT_EQ(worst[0],
            std::make_pair(r.local_error.worst_group, r.local_error.worst_segment));
  const auto estimate = [&](const std::pair<int, int>& s) {
    return r.local_error.groups[s.first].segments[s.second].max_scaled;
  };
  EXPECT_GE(estimate(worst[0]), estimate(worst[1]));
  EXPECT_GE(estimate(worst[1]), estimate(worst[2]));
}

TEST(LocalError, BlownUpSegmentIsTheWorstNotAPass) {
  auto o = Make(4, 2);
  SetExact(o.get());
  o->layout->state(1, 3)[0] = std::numeric_limits<double>::quiet_NaN();
  const LocalErrorReport r = EstimateLocalError(o->problem, *o->map, *o->layout);
  EXPECT_FALSE(r.max_scaled < 1.0) << Describe(r);
  EXPECT_FALSE(r.groups[1].segments[1].max_scaled < 1.0);
}

}  // namespace
}  // namespace ttc
