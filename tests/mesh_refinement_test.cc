// Error-controlled refinement on a problem whose difficulty sits in one place: a fast
// oscillator whose frequency rises 17-fold over the horizon. Refinement reaches the
// tolerance with fewer fast segments than equal segments need, and the closed-form
// error of the result is of the size of the estimate.
#include "src/solve/mesh_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "src/solve/feasibility.h"
#include "src/transcription/scheme.h"

namespace ttc {
namespace {

//   x' = u + eps y1 (slow);  y1' = omega(t) y2,  y2' = -omega(t) y1 (fast),
//   omega(t) = omega0 + omega1 t:  y1 = cos(theta), y2 = -sin(theta),
//   theta = omega0 t + omega1 t^2 / 2.
class Chirp {
 public:
  double omega0 = 5.0, omega1 = 40.0, eps = 0.5, final_time = 2.0;
  // When >= 0: the rates cannot be evaluated (NaN) within 1e-9 of this time, so a mesh
  // with a node there finds no feasible point.
  double nan_at = -1;

  // The control's lower bound: 1 fixes u (and so the objective) by the dynamics; below
  // it the homotopy bisects on x(T).
  explicit Chirp(double u_min = 1.0) {
    spec_.name = "chirp";
    spec_.groups = {{"slow", {{"x", {-10, 10}, 1.0}}},
                    {"fast", {{"y1", {-2, 2}, 1.0}, {"y2", {-2, 2}, 1.0}}}};
    spec_.controls = {{"u", {u_min, 1.0}, 1.0}};
    spec_.initial_conditions = {{0, 0.0}, {1, 1.0}, {2, 0.0}};
    spec_.final_time = {"T", {final_time, final_time}, 1.0};
    spec_.objective_state = 0;
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T& t, T* xdot) const {
    using std::abs;
    const T nan = nan_at >= 0 && abs(t - T(nan_at)) < T(1e-9)
                      ? T(std::numeric_limits<double>::quiet_NaN())
                      : T(0);
    const T omega = omega0 + omega1 * t + nan;
    xdot[0] = u[0] + eps * x[1] + nan;
    xdot[1] = omega * x[2];
    xdot[2] = -omega * x[1];
  }
  template <typename T>
  void PathConstraints(const T*, const T*, const T&, T*) const {}
  template <typename T>
  void TerminalConstraints(const T*, T*) const {}

  double Theta(double t) const { return omega0 * t + 0.5 * omega1 * t * t; }

 private:
  ProblemSpec spec_;
};

StagedProblem<Chirp> Staged(const Chirp& chirp, const Scheme& scheme) {
  return {chirp,
          [&chirp](VariableLayout* layout) {
            *layout->final_time() = chirp.final_time;
            for (int p = 0; p < layout->num_control_points(); ++p)
              layout->control(p)[0] = 1;
            for (int n = 0; n < layout->grid(1).num_nodes(); ++n)
              layout->state(1, n)[0] = 1;
          },
          scheme};
}

// Refines the chirp from 2/8 (every test here starts there).
RefinedSolution RefineChirp(const Chirp& chirp, const HomotopySettings& settings,
                            const MeshRefinementSettings& mesh) {
  return SolveRefined(Staged(chirp, TwoTimescaleScheme(2, 2, 4)), nullptr, settings,
                      nullptr, mesh);
}

HomotopySettings FeasibilityOnly() {
  HomotopySettings s;
  s.max_steps = 1;  // the objective is fixed by the dynamics: only feasibility matters
  s.defect_tolerance = 1e-10;
  return s;
}

// Feasible for `chirp`, checked on a transcription built afresh at the layout's point.
bool FeasibleFor(const Chirp& chirp, const VariableLayout& layout) {
  VariableLayout l = layout;
  const std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(l);
  const Transcription t = BuildTranscription(chirp, *map, &l, TranscriptionOptions{});
  return CheckFeasibility(t).feasible(1e-6, 1e-6);
}

// Largest |y - closed form| over the fast group's nodes.
double ExactFastError(const Chirp& chirp, const VariableLayout& layout) {
  double worst = 0;
  for (int n = 0; n < layout.grid(1).num_nodes(); ++n) {
    const double theta = chirp.Theta(layout.grid(1).node_tau[n] * chirp.final_time);
    worst = std::max({worst, std::abs(layout.state(1, n)[0] - std::cos(theta)),
                      std::abs(layout.state(1, n)[1] + std::sin(theta))});
  }
  return worst;
}

TEST(MeshRefinement, ReachesTheToleranceWithFewerSegmentsThanEqualOnes) {
  const Chirp chirp;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-6;
  mesh.max_passes = 12;
  const RefinedSolution refined = RefineChirp(chirp, FeasibilityOnly(), mesh);
  ASSERT_TRUE(refined.mesh_converged) << refined.message;
  EXPECT_LE(refined.local_error.max_scaled, mesh.tolerance);
  const int refined_fast = refined.solution.layout->grid(1).segments;
  const double refined_exact = ExactFastError(chirp, *refined.solution.layout);
  std::cout << refined.message << "\n  closed-form error at the fast nodes "
            << refined_exact << "\n";
  // The slow group is refined less than the fast one: each on its own.
  EXPECT_LT(refined.solution.layout->grid(0).segments, refined_fast);

  // Equal segments, doubled until the estimate is within the tolerance.
  int uniform_fast = 0;
  for (int slow = 2; slow <= 256 && uniform_fast == 0; slow *= 2) {
    const StagedSolution s = SolveStaged(Staged(chirp, TwoTimescaleScheme(2, slow, 4)),
                                         nullptr, FeasibilityOnly(), nullptr);
    const LocalErrorReport e = EstimateLocalError(chirp, *s.map, *s.layout);
    std::cout << "  equal " << slow << "/" << 4 * slow << ": largest estimate "
              << e.max_scaled << ", closed-form error "
              << ExactFastError(chirp, *s.layout) << "\n";
    if (e.max_scaled <= mesh.tolerance) uniform_fast = 4 * slow;
  }
  ASSERT_GT(uniform_fast, 0);
  EXPECT_LT(refined_fast, uniform_fast);
  // The estimate is local, the closed-form error global (it accumulates over the
  // segments); within the tolerance it stays within a small multiple of it.
  EXPECT_LT(refined_exact, 20 * mesh.tolerance);
  // Every pass is recorded, each finer than the last in some group and coarser in none.
  ASSERT_GE(refined.history.size(), 2u);
  for (size_t k = 1; k < refined.history.size(); ++k) {
    const std::vector<int>& now = refined.history[k].scheme.segments;
    const std::vector<int>& before = refined.history[k - 1].scheme.segments;
    EXPECT_GE(now[0], before[0]);
    EXPECT_GE(now[1], before[1]);
    EXPECT_GT(now[0] + now[1], before[0] + before[1]);
  }
}

// Null-space smoothing with MeshSmoothing::kLastMesh: it runs only in one
// extra solve of the mesh that met the tolerance, recorded as its own pass, and the
// result is that pass's, estimated again. (The chirp's states are fixed by its dynamics,
// so the steps can only be rejected: this checks where the stage runs, not what it
// does; tests/homotopy_test.cc checks that.)
TEST(MeshRefinement, SmoothsTheFirstTheLastOrEveryMesh) {
  const Chirp chirp;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;
  mesh.max_passes = 12;
  const RefinedSolution plain = RefineChirp(chirp, FeasibilityOnly(), mesh);
  ASSERT_TRUE(plain.mesh_converged) << plain.message;
  HomotopySettings settings = FeasibilityOnly();
  settings.null_space_smoothing.max_steps = 2;
  mesh.smoothing = MeshSmoothing::kLastMesh;
  const RefinedSolution smoothed = SolveRefined(
      Staged(chirp, TwoTimescaleScheme(2, 2, 4)), nullptr, settings, nullptr, mesh);
  ASSERT_TRUE(smoothed.mesh_converged) << smoothed.message;
  ASSERT_EQ(smoothed.history.size(), plain.history.size() + 1);
  for (size_t k = 0; k + 1 < smoothed.history.size(); ++k) {
    EXPECT_FALSE(smoothed.history[k].smoothed) << k;
    EXPECT_EQ(smoothed.history[k].scheme.segments, plain.history[k].scheme.segments);
  }
  const MeshPass& last = smoothed.history.back();
  EXPECT_TRUE(last.smoothed);
  EXPECT_EQ(last.scheme.segments, plain.history.back().scheme.segments);
  EXPECT_EQ(smoothed.solution.result.null_space_smoothing.steps.size(), 2u);
  EXPECT_LE(smoothed.local_error.max_scaled, mesh.tolerance);

  // kEveryPass: every pass runs it, and no extra pass is needed; kFirstMesh: the first.
  mesh.smoothing = MeshSmoothing::kEveryPass;
  const RefinedSolution every = RefineChirp(chirp, settings, mesh);
  ASSERT_TRUE(every.mesh_converged) << every.message;
  EXPECT_EQ(every.history.size(), plain.history.size());
  for (const MeshPass& p : every.history) EXPECT_TRUE(p.smoothed);
  mesh.smoothing = MeshSmoothing::kFirstMesh;
  const RefinedSolution first = RefineChirp(chirp, settings, mesh);
  ASSERT_TRUE(first.mesh_converged) << first.message;
  ASSERT_EQ(first.history.size(), plain.history.size());
  for (size_t k = 0; k < first.history.size(); ++k)
    EXPECT_EQ(first.history[k].smoothed, k == 0) << k;
}

// MeshRefinementSettings::first_mesh_on_easier_model: the first mesh is solved and
// smoothed on the easier model only (a slower chirp), every later pass on the problem's
// own, and the answer is feasible for the problem. A first mesh already within the
// tolerance is solved again on the problem's model, on the same mesh.
TEST(MeshRefinement, FirstMeshOnTheEasierModelThenTheProblemsOwn) {
  const Chirp chirp;
  Chirp slower;
  slower.omega1 = 30.0;
  StagedProblem<Chirp> staged = Staged(chirp, TwoTimescaleScheme(2, 2, 4));
  staged.easier_models = {{"omega1=30", std::make_shared<Chirp>(slower)}};
  HomotopySettings settings = FeasibilityOnly();
  settings.null_space_smoothing.max_steps = 2;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;
  mesh.max_passes = 12;
  mesh.first_mesh_on_easier_model = true;
  const RefinedSolution r = SolveRefined(staged, nullptr, settings, nullptr, mesh);
  ASSERT_TRUE(r.mesh_converged) << r.message;
  ASSERT_GE(r.history.size(), 2u);
  EXPECT_EQ(r.history[0].easier_model, "omega1=30");
  EXPECT_TRUE(r.history[0].smoothed);
  for (size_t k = 1; k < r.history.size(); ++k) {
    EXPECT_EQ(r.history[k].easier_model, "") << k;
    EXPECT_FALSE(r.history[k].smoothed) << k;
  }
  EXPECT_EQ(r.solution.result.easier_model, "");
  EXPECT_TRUE(FeasibleFor(chirp, *r.solution.layout));
  EXPECT_LE(r.local_error.max_scaled, mesh.tolerance);

  // A tolerance the first mesh meets: the same mesh again, on the problem's model.
  mesh.tolerance = 10;
  const RefinedSolution loose = SolveRefined(staged, nullptr, settings, nullptr, mesh);
  ASSERT_TRUE(loose.mesh_converged) << loose.message;
  ASSERT_EQ(loose.history.size(), 2u) << loose.message;
  EXPECT_EQ(loose.history[0].easier_model, "omega1=30");
  EXPECT_EQ(loose.history[1].easier_model, "");
  EXPECT_EQ(loose.history[1].scheme.segments, loose.history[0].scheme.segments);
  EXPECT_TRUE(FeasibleFor(chirp, *loose.solution.layout));

  // Off: the first pass is the problem's own (through the easier model).
  mesh.first_mesh_on_easier_model = false;
  const RefinedSolution off = SolveRefined(staged, nullptr, settings, nullptr, mesh);
  ASSERT_FALSE(off.history.empty());
  EXPECT_EQ(off.history[0].easier_model, "");
}

// A first mesh started from an alternative guess (the first stage from the guess cannot
// even be evaluated: NaN) is said so in the refinement's message, which otherwise ends
// with the last pass's homotopy (a resampled start, no fallback).
TEST(MeshRefinement, MessageSaysHowTheFirstMeshWasStarted) {
  const Chirp chirp;
  StagedProblem<Chirp> staged = Staged(chirp, TwoTimescaleScheme(2, 2, 4));
  const GuessFiller good = staged.guess;
  staged.guess = [good](VariableLayout* layout) {
    good(layout);
    layout->state(1, 1)[0] = std::numeric_limits<double>::quiet_NaN();
  };
  staged.alternatives = {{"test start", good}};
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;
  mesh.max_passes = 12;
  const RefinedSolution r =
      SolveRefined(staged, nullptr, FeasibilityOnly(), nullptr, mesh);
  ASSERT_TRUE(r.mesh_converged) << r.message;
  ASSERT_GT(r.history.size(), 1u);
  EXPECT_EQ(r.solution.result.started_from, "");  // the last pass: resampled
  EXPECT_NE(r.message.find("first mesh: first stage stalled from the guess, restarted "
                           "from the test start"),
            std::string::npos)
      << r.message;
}

// A pass whose solve finds no feasible point is tried again from the last feasible pass
// with half as many segments bisected (the worst). The chirp is made unevaluable at one
// time that is a node of the second mesh (every flagged segment of the first bisected)
// and of no mesh that bisects only the worst half.
TEST(MeshRefinement, AFailedPassIsTriedAgainWithHalfTheBisections) {
  Chirp chirp;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;
  mesh.max_passes = 12;
  const Scheme first = TwoTimescaleScheme(2, 2, 4);
  // The first pass as the refinement solves and estimates it, and its two bisections.
  const StagedSolution s =
      SolveStaged(Staged(chirp, first), nullptr, FeasibilityOnly(), nullptr);
  const LocalErrorReport e = EstimateLocalError(chirp, *s.map, *s.layout, mesh.estimate);
  std::vector<SegmentEdges> edges;
  std::vector<std::vector<bool>> flagged;
  for (int g = 0; g < 2; ++g) {
    edges.push_back(s.layout->grid(g).edges);
    flagged.emplace_back();
    for (const SegmentLocalError& segment : e.groups[g].segments)
      flagged.back().push_back(segment.max_scaled > mesh.tolerance);
  }
  auto nodes_of = [&](const std::vector<SegmentEdges>& refined) {
    Scheme scheme = first;
    scheme.edges = refined;
    scheme.segments = {refined[0].segments(), refined[1].segments()};
    const std::unique_ptr<VariableLayout> layout = MakeLayout(chirp.spec(), scheme);
    std::vector<double> t;
    // Where the rates are evaluated: nodes and collocation points, every group.
    for (int g = 0; g < 2; ++g) {
      for (double tau : layout->grid(g).node_tau) t.push_back(tau * chirp.final_time);
      for (double tau : layout->grid(g).collocation_tau)
        t.push_back(tau * chirp.final_time);
    }
    return t;
  };
  const std::vector<double> full = nodes_of(BisectSegments(edges, flagged));
  const std::vector<double> half =
      nodes_of(BisectSegments(edges, internal::WorstOfFlagged(flagged, e, {}, 0.5)));
  ASSERT_LT(half.size(), full.size());
  for (double t : full) {
    // Not an edge of any bisection (edges are dyadic fractions of the horizon): the
    // local error estimate compares at points evenly spaced over each segment, so an
    // edge of the second mesh is a comparison point of the first.
    const double dyadic = t / chirp.final_time * 1024;
    bool shared = std::abs(dyadic - std::round(dyadic)) < 1e-9;
    for (double h : half) shared = shared || std::abs(t - h) < 1e-6;
    if (!shared) {
      chirp.nan_at = t;
      break;
    }
  }
  ASSERT_GE(chirp.nan_at, 0);

  const RefinedSolution r = RefineChirp(chirp, FeasibilityOnly(), mesh);
  ASSERT_GE(r.history.size(), 3u) << r.message;
  EXPECT_TRUE(r.history[0].feasible);
  EXPECT_FALSE(r.history[1].feasible) << r.message;  // the full bisection
  EXPECT_EQ(r.history[1].split_fraction, 1);
  EXPECT_TRUE(r.history[2].feasible) << r.message;
  EXPECT_EQ(r.history[2].split_fraction, 0.5);
  EXPECT_LT(r.history[2].scheme.segments[1], r.history[1].scheme.segments[1]);
  EXPECT_NE(r.message.find("found no feasible point, tried"), std::string::npos)
      << r.message;
  // Whatever came after, the answer is feasible: either the refinement met the
  // tolerance, or it ended on the last feasible pass's point and says so.
  EXPECT_TRUE(r.solution.result.feasible) << r.message;
  if (!r.mesh_converged)
    EXPECT_NE(r.message.find("the result is"), std::string::npos) << r.message;
  std::cout << r.message << "\n";

  // Without the retries, the refinement stops at the failed pass.
  mesh.halvings_after_failed_pass = 0;
  const RefinedSolution plain = RefineChirp(chirp, FeasibilityOnly(), mesh);
  ASSERT_EQ(plain.history.size(), 2u) << plain.message;
  EXPECT_FALSE(plain.solution.result.feasible);
  EXPECT_FALSE(plain.mesh_converged);
}

// The chirp's fast block has lambda = +-i omega(t): SplitToStiffness bisects the fast
// segments until omega h <= the limit, with omega the largest at the original
// segment's nodes (its end), and splits the slow group only where nesting needs it.
TEST(MeshRefinement, SplitToStiffnessBoundsLambdaHOnTheFinestGroup) {
  const Chirp chirp;
  const Scheme scheme = TwoTimescaleScheme(2, 2, 4);
  auto layout = MakeLayout(chirp.spec(), scheme);
  auto map = MakeCrossGridMap(*layout);
  *layout->final_time() = chirp.final_time;
  const StiffnessReport stiffness = EstimateStiffness(chirp, *map, *layout);
  const std::vector<SegmentEdges> before = {layout->grid(0).edges, layout->grid(1).edges};
  const double limit = 2.0;
  const std::vector<SegmentEdges> after =
      internal::SplitToStiffness(before, stiffness, limit, false, before);
  const double T = chirp.final_time;
  const double h_old = T / 8;
  for (int i = 0; i < after[1].segments(); ++i) {
    const double t0 = T * after[1].edges[i] / double(after[1].units);
    const double h = T * after[1].width(i) / double(after[1].units);
    // The original segment's end: the largest omega at its nodes.
    const double t_end_old = h_old * (std::floor(t0 / h_old + 1e-9) + 1);
    const double omega = chirp.omega0 + chirp.omega1 * t_end_old;
    EXPECT_LE(omega * h, limit * (1 + 1e-12)) << i;
    // Bisection stops at the first width within the limit.
    EXPECT_GT(2 * omega * h, limit) << i;
  }
  // The slow group keeps its 2 segments (its centres and edges are fast edges already).
  EXPECT_EQ(after[0].segments(), 2);
  // Fewer fast segments than equal ones under the largest omega (85 rad/s): 2^7 = 128.
  EXPECT_LT(after[1].segments(), 128);
  EXPECT_GT(after[1].segments(), 8);
}

// The standard scheme's groups share one grid: a segment flagged in any group is split
// in all of them, and groups whose grids differ are refused.
TEST(MeshRefinement, UniteSplitsAcrossGroupsKeepsOneGrid) {
  const std::vector<SegmentEdges> edges = {UniformEdges(3), UniformEdges(3)};
  std::vector<std::vector<bool>> split = {{true, false, false}, {false, false, true}};
  internal::UniteSplitsAcrossGroups(edges, &split);
  const std::vector<bool> both = {true, false, true};
  EXPECT_EQ(split[0], both);
  EXPECT_EQ(split[1], both);
  std::vector<std::vector<bool>> uneven = {{true, false, false}, {false, false, true, false}};
  const std::vector<SegmentEdges> differ = {UniformEdges(3), UniformEdges(4)};
  EXPECT_THROW(internal::UniteSplitsAcrossGroups(differ, &uneven), std::logic_error);
}

// With the a-priori size the refinement still ends within the tolerance, and its
// finest mesh has omega h within the limit everywhere.
TEST(MeshRefinement, AprioriMeshSizeStillReachesTheTolerance) {
  const Chirp chirp;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-6;
  mesh.max_passes = 12;
  mesh.max_lambda_h = 1.0;
  const RefinedSolution refined = RefineChirp(chirp, FeasibilityOnly(), mesh);
  ASSERT_TRUE(refined.mesh_converged) << refined.message;
  std::cout << refined.message << "\n";
  const GroupGrid& fast = refined.solution.layout->grid(1);
  for (int i = 0; i < fast.segments; ++i) {
    const double t1 = fast.node_tau[2 * i + 2] * chirp.final_time;
    const double h = fast.Width(i) * chirp.final_time;
    EXPECT_LE((chirp.omega0 + chirp.omega1 * t1) * h, 2 * mesh.max_lambda_h) << i;
  }
}

// The carried bracket (MeshRefinementSettings::carried_bracket_within): with the chirp's
// control free in [0, 1], minimizing x(T) is a bisection on every pass. Carried, a
// pass after the first starts its bisection at the bound an earlier mesh did not reach,
// so it spends fewer iterations, ends within the bracket of the uncarried answer, and
// its message names the mesh whose bound it is.
TEST(MeshRefinement, CarriedBracketSavesTheLaterPassesBoundSteps) {
  Chirp chirp(0.0);
  chirp.omega1 = 10.0;
  HomotopySettings settings;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;
  mesh.max_passes = 12;
  mesh.carried_bracket_within = 0;  // every pass brackets on its own
  const RefinedSolution own = RefineChirp(chirp, settings, mesh);
  ASSERT_TRUE(own.mesh_converged) << own.message;
  ASSERT_TRUE(own.solution.result.converged) << own.solution.result.message;
  ASSERT_GE(own.history.size(), 2u);
  mesh.carried_bracket_within = 1e12;  // every pass may hand its bracket on
  const RefinedSolution carried = RefineChirp(chirp, settings, mesh);
  ASSERT_TRUE(carried.mesh_converged) << carried.message;
  ASSERT_TRUE(carried.solution.result.converged) << carried.solution.result.message;
  std::cout << "own: " << own.solution.result.message
            << "\ncarried: " << carried.solution.result.message << "\n";
  EXPECT_EQ(carried.history.size(), own.history.size());
  // The first pass is the same solve; the later ones start bracketed.
  EXPECT_EQ(carried.history[0].iterations, own.history[0].iterations);
  int own_later = 0, carried_later = 0;
  for (size_t k = 1; k < own.history.size(); ++k) own_later += own.history[k].iterations;
  for (size_t k = 1; k < carried.history.size(); ++k)
    carried_later += carried.history[k].iterations;
  EXPECT_LT(carried_later, own_later);
  EXPECT_NEAR(carried.solution.result.objective, own.solution.result.objective,
              settings.bracket);
  // The last pass's lower end is an earlier mesh's bound, and the message says whose.
  const std::string& message = carried.solution.result.message;
  const std::string on = "not reached on ";
  const size_t at = message.find(on);
  ASSERT_NE(at, std::string::npos) << message;
  const size_t from = at + on.size();
  const std::string whose =
      message.substr(from, message.find_first_of("; ", from) - from);
  bool earlier = false;
  for (size_t k = 0; k + 1 < carried.history.size(); ++k)
    earlier = earlier || whose == internal::SegmentsText(carried.history[k].scheme);
  EXPECT_TRUE(earlier) << whose << " in " << message;
  EXPECT_EQ(own.solution.result.message.find("not reached on "), std::string::npos)
      << own.solution.result.message;
}

TEST(MeshRefinement, MeshFirstSolvesEarlyPassesToFeasibilityThenBisectsEveryPass) {
  Chirp chirp(0.0);
  chirp.omega1 = 10.0;  // the control is free, so every pass can bisect
  HomotopySettings settings;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-4;
  mesh.max_passes = 12;
  const RefinedSolution every = RefineChirp(chirp, settings, mesh);
  ASSERT_TRUE(every.mesh_converged) << every.message;
  ASSERT_TRUE(every.solution.result.converged) << every.solution.result.message;

  mesh.bisect_within = 10;
  std::vector<int> stages(1, 0);  // homotopy stages of each pass
  const RefinedSolution first = SolveRefined(
      Staged(chirp, TwoTimescaleScheme(2, 2, 4)), nullptr, settings,
      [&](const HomotopyStep&) { ++stages.back(); }, mesh,
      [&](const MeshPass&) { stages.push_back(0); });
  stages.pop_back();
  ASSERT_TRUE(first.mesh_converged) << first.message;
  ASSERT_TRUE(first.solution.result.converged) << first.solution.result.message;
  ASSERT_EQ(stages.size(), first.history.size());
  std::cout << "every pass: " << every.solution.result.message
            << "\nmesh first: " << first.solution.result.message << "\n";
  // Single stages until a pass within 10x of the tolerance, then bisections to the end.
  bool reached = false;
  int single = 0, bisected = 0;
  for (size_t k = 0; k < first.history.size(); ++k) {
    if (reached) {
      EXPECT_GT(stages[k], 1) << "pass " << k + 1;
      ++bisected;
    } else {
      EXPECT_EQ(stages[k], 1) << "pass " << k + 1;
      ++single;
    }
    reached =
        reached || first.history[k].max_error <= mesh.bisect_within * mesh.tolerance;
  }
  EXPECT_GE(single, 2);  // the test would not see the rule otherwise
  EXPECT_GE(bisected, 1);
  // The answer is bracketed on its own last mesh, as every pass's is.
  EXPECT_NEAR(first.solution.result.objective, every.solution.result.objective,
              settings.bracket);
}

TEST(MeshRefinement, StopsAtItsBudgetAndSaysSo) {
  const Chirp chirp;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-9;
  mesh.max_passes = 2;
  const RefinedSolution r = RefineChirp(chirp, FeasibilityOnly(), mesh);
  EXPECT_FALSE(r.mesh_converged);
  EXPECT_EQ(r.history.size(), 2u);
  EXPECT_NE(r.message.find("NOT within the tolerance"), std::string::npos) << r.message;
  mesh.max_passes = 10;
  mesh.max_segments = 20;
  const RefinedSolution s = RefineChirp(chirp, FeasibilityOnly(), mesh);
  EXPECT_FALSE(s.mesh_converged);
  EXPECT_NE(s.message.find("over the budget of 20"), std::string::npos) << s.message;
}

// The standard scheme has one grid: refining it keeps every group on the same edges,
// whichever group's error asked for a split.
TEST(MeshRefinement, StandardSchemeRefinesItsSingleGrid) {
  const Chirp chirp;
  MeshRefinementSettings mesh;
  mesh.tolerance = 1e-5;
  mesh.max_passes = 12;
  const RefinedSolution r = SolveRefined(Staged(chirp, StandardScheme(2, 4)), nullptr,
                                         FeasibilityOnly(), nullptr, mesh);
  ASSERT_TRUE(r.mesh_converged) << r.message;
  ASSERT_GE(r.history.size(), 2u);
  for (const MeshPass& pass : r.history) {
    EXPECT_EQ(pass.scheme.segments[0], pass.scheme.segments[1]) << r.message;
  }
  const VariableLayout& layout = *r.solution.layout;
  EXPECT_TRUE(layout.grid(0).edges == layout.grid(1).edges);
  // Only the fast states need the splits; the standard scheme pays for them in both.
  EXPECT_GT(layout.grid(0).segments, 4);
}

}  // namespace
}  // namespace ttc
