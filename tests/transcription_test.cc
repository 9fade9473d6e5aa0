// The multi-rate transcription on the closed-form two-rate oscillator.
#include "src/transcription/transcription.h"

#include <gtest/gtest.h>

#include "problems/two_rate_oscillator/two_rate_oscillator.h"

namespace ttc {
namespace {

struct Built {
  TwoRateOscillator problem;
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
  Transcription transcription;
};

// Empty edges: equal segments.
std::unique_ptr<Built> Build(int slow, int fast, TranscriptionOptions options = {},
                             const std::vector<SegmentEdges>& edges = {}) {
  auto b = std::make_unique<Built>();
  const ProblemSpec& spec = b->problem.spec();
  std::vector<StateGroupSpec> groups;
  const int segments[2] = {slow, fast};
  for (int g = 0; g < 2; ++g) {
    StateGroupSpec s{
        spec.groups[g].name, {}, segments[g], edges.empty() ? SegmentEdges{} : edges[g]};
    for (const NamedQuantity& q : spec.groups[g].states) s.states.push_back(q.name);
    groups.push_back(s);
  }
  b->layout = std::make_unique<VariableLayout>(groups, std::vector<std::string>{"u"});
  std::vector<GroupGrid> grids = {b->layout->grid(0), b->layout->grid(1)};
  b->map = std::make_unique<CrossGridMap>(grids);
  *b->layout->final_time() = b->problem.final_time;
  ApplyBoundaryConditions(spec, b->layout.get());
  b->transcription = BuildTranscription(b->problem, *b->map, b->layout.get(), options);
  return b;
}

// Puts the exact solution on every node.
void SetExact(Built* b) {
  for (int g = 0; g < 2; ++g) {
    const int first = b->problem.spec().first_state_of_group(g);
    for (int n = 0; n < b->layout->grid(g).num_nodes(); ++n) {
      double state[4];
      b->problem.Exact(b->layout->grid(g).node_tau[n] * b->problem.final_time, state);
      for (int k = 0; k < b->layout->num_states(g); ++k)
        b->layout->state(g, n)[k] = state[first + k];
    }
  }
}

double MaxAbsResidual(Built* b, const std::string& kind) {
  ceres::Problem::EvaluateOptions eval;
  for (const ResidualLabel& l : b->transcription.residuals) {
    if (l.kind == kind) eval.residual_blocks.push_back(l.id);
  }
  std::vector<double> r;
  b->transcription.problem->Evaluate(eval, nullptr, &r, nullptr, nullptr);
  double worst = 0;
  for (double v : r) worst = std::max(worst, std::abs(v));
  return worst;
}

TEST(Transcription, ResidualCountsFollowThePaper) {
  auto b = Build(3, 12);
  int defects = 0, path = 0, terminal = 0;
  for (const ResidualLabel& l : b->transcription.residuals) {
    const int n = static_cast<int>(l.rows.size());
    if (l.kind == "defect") defects += n;
    if (l.kind == "path") path += n;
    if (l.kind == "terminal") terminal += n;
  }
  EXPECT_EQ(defects, 2 * 1 * 3 + 2 * 3 * 12);
  EXPECT_EQ(path, 4 * 12 + 1);
  EXPECT_EQ(terminal, 1);
}

// The exact solution satisfies the discrete equations to the scheme's truncation error.
// Eq. (9)'s C falls like h^6 (collocation_weights_test); the residual is C / h (a rate
// error, residuals/collocation_residuals.h), so it falls like h^5: 32x per halving.
TEST(Transcription, ExactSolutionDefectsShrinkWithTheMesh) {
  double previous = 0;
  for (int k = 0; k < 3; ++k) {
    const int slow = 8 << k;
    auto b = Build(slow, 4 * slow);
    SetExact(b.get());
    const double defect = MaxAbsResidual(b.get(), "defect");
    std::cout << slow << "/" << 4 * slow << ": max defect " << defect << "\n";
    if (k > 0) {
      EXPECT_GT(previous / defect, 25.0) << "slow segments " << slow;  // 2^5 = 32 ideal
    }
    previous = defect;
  }
  EXPECT_LT(previous, 1e-5);
}

double SolveAndCompare(int slow, int fast, std::string* report,
                       const std::vector<SegmentEdges>& edges = {}) {
  auto b = Build(slow, fast, {}, edges);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, b->transcription.problem.get(), &summary);
  *report = summary.BriefReport();
  EXPECT_LT(MaxAbsResidual(b.get(), "defect"), 1e-10) << summary.BriefReport();
  double worst = 0;
  for (int g = 0; g < 2; ++g) {
    const int first = b->problem.spec().first_state_of_group(g);
    for (int n = 0; n < b->layout->grid(g).num_nodes(); ++n) {
      double state[4];
      b->problem.Exact(b->layout->grid(g).node_tau[n] * b->problem.final_time, state);
      for (int k = 0; k < b->layout->num_states(g); ++k) {
        worst = std::max(worst, std::abs(b->layout->state(g, n)[k] - state[first + k]));
      }
    }
  }
  return worst;
}

// Solving from a crude guess recovers the closed form at every node, with the error
// falling at the scheme's order as the mesh is refined.
TEST(Transcription, SolvesToTheClosedForm) {
  double previous = 0;
  for (int k = 0; k < 4; ++k) {
    std::string report;
    const int slow = 4 << k;
    const double error = SolveAndCompare(slow, 4 * slow, &report);
    std::cout << slow << "/" << 4 * slow << ": max node error " << error << "\n";
    // Measured 5.2, 5.8, 5.9: the node error converges like h^6 once the fast
    // oscillation is resolved.
    if (k >= 2) EXPECT_GT(std::log2(previous / error), 5.5) << slow;
    previous = error;
  }
  EXPECT_LT(previous, 1e-6);
}

// Unequal segments: the fast group's 16 equal segments, with its first 8 (the first
// half of the horizon) split once more, and the first of the slow group's four
// segments split: 24 fast and 5 slow segments, nested. The extra segments where they
// are lower the error of the nodes there; the solution stays the closed form.
TEST(Transcription, SolvesToTheClosedFormOnUnequalSegments) {
  SegmentEdges fast{64, {}};
  for (int e = 0; e < 32; e += 2) fast.edges.push_back(e);  // width 2 up to t/T = 1/2
  for (int e = 32; e <= 64; e += 4) fast.edges.push_back(e);
  const SegmentEdges slow{64, {0, 8, 16, 32, 48, 64}};
  ASSERT_EQ(ValidateNesting({slow, fast}), "");
  std::string report;
  const double refined = SolveAndCompare(5, 24, &report, {slow, fast});
  const double coarse = SolveAndCompare(4, 16, &report);
  const double fine = SolveAndCompare(8, 32, &report);
  std::cout << "4/16: " << coarse << ", unequal 5/24: " << refined << ", 8/32: " << fine
            << "\n";
  EXPECT_LT(refined, coarse);
  EXPECT_GT(refined, fine);  // the second half is still on the coarse segments
}

}  // namespace
}  // namespace ttc

namespace ttc {
namespace {

// The same problem with all its states in one group.
template <class Problem>
WithSpec<Problem> SingleGroup(const Problem& p) {
  ProblemSpec spec = p.spec();
  StateGroupDecl merged{"all", {}};
  for (const StateGroupDecl& g : spec.groups) {
    merged.states.insert(merged.states.end(), g.states.begin(), g.states.end());
  }
  spec.groups = {merged};
  return WithSpec<Problem>(p, std::move(spec));
}

std::vector<double> SortedResiduals(Transcription* t, const std::string& kind) {
  ceres::Problem::EvaluateOptions eval;
  for (const ResidualLabel& l : t->residuals) {
    if (l.kind == kind) eval.residual_blocks.push_back(l.id);
  }
  std::vector<double> r;
  t->problem->Evaluate(eval, nullptr, &r, nullptr, nullptr);
  std::sort(r.begin(), r.end());
  return r;
}

// Ratio 1 puts both groups on one grid: the same discrete equations as one group holding
// every state (the standard scheme), up to the order of the rows.
TEST(Transcription, RatioOneIsTheStandardScheme) {
  const TwoRateOscillator problem;
  const WithSpec<TwoRateOscillator> single = SingleGroup(problem);
  auto two = std::make_unique<Built>();
  {
    auto b = Build(6, 6);
    SetExact(b.get());
    // Nudge the nodes off the exact solution so that the defects are far from zero.
    double* v = b->layout->state(0, 0);
    for (int k = 0; k < b->layout->num_parameters() - 1; ++k)
      v[k] += 1e-3 * std::sin(7.0 * k);
    two = std::move(b);
  }
  // One-group layout with the same node values.
  std::vector<StateGroupSpec> groups = {{"all", {"x", "y1", "y2", "w"}, 6}};
  VariableLayout layout(groups, {"u"});
  CrossGridMap map({layout.grid(0)});
  for (int n = 0; n < layout.grid(0).num_nodes(); ++n) {
    layout.state(0, n)[0] = two->layout->state(0, n)[0];
    for (int k = 0; k < 3; ++k) layout.state(0, n)[1 + k] = two->layout->state(1, n)[k];
  }
  for (int p = 0; p < layout.num_control_points(); ++p)
    layout.control(p)[0] = two->layout->control(p)[0];
  *layout.final_time() = *two->layout->final_time();
  Transcription one = BuildTranscription(single, map, &layout, {});
  for (const char* kind : {"defect", "path", "terminal"}) {
    const std::vector<double> a = SortedResiduals(&two->transcription, kind);
    const std::vector<double> b = SortedResiduals(&one, kind);
    ASSERT_EQ(a.size(), b.size()) << kind;
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_NEAR(a[i], b[i], 1e-13 * std::max(1.0, std::abs(a[i]))) << kind << " " << i;
    }
  }
  EXPECT_GT(SortedResiduals(&one, "defect").back(), 1e-4);  // not trivially zero
}

}  // namespace
}  // namespace ttc
