// Boundary-condition continuation (src/solve/staged_solve.h) on a small car problem:
// px' = cos(theta), py' = sin(theta), theta' = w, |w| <= 1, over T = 10 s at speed 1,
// from the origin heading 0 to px(T) = 4, py(T) = 0, heading 0: 4 m in 10 s, so the car
// must weave. Its guess, every state linear between the ends (theta = py = 0), is a
// stationary point of the first stage's least squares: with theta = 0 the py defects
// vanish and the px defects do not depend on theta, so no Gauss-Newton step turns the
// car; the guess alone stalls. Its neighbour, the same car to (4, 2) heading 1 rad, is
// solved from its own linear guess (which breaks the symmetry) and moved to (4, 0, 0).
#include "src/solve/staged_solve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace ttc {
namespace {

constexpr double kT = 10.0;

class Car {
 public:
  // `slip` > 0: px' = cos(theta) - slip theta, an easier model for model continuation
  // (its px defects depend on theta at theta = 0, so the linear guess is not stationary).
  Car(double px_final, double py_final, double theta_final, double slip = 0)
      : slip_(slip) {
    spec_.name = "car";
    spec_.groups = {{"motion",
                     {{"px", {-100, 100}, 1.0},
                      {"py", {-100, 100}, 1.0},
                      {"theta", {-10, 10}, 1.0}}}};
    spec_.controls = {{"w", {-1, 1}, 1.0}};
    spec_.initial_conditions = {{0, 0.0}, {1, 0.0}, {2, 0.0}};
    spec_.final_conditions = {{0, px_final}, {1, py_final}, {2, theta_final}};
    spec_.final_time = {"T", {kT, kT}, 1.0};
    spec_.objective_state = 0;  // fixed by a final condition: feasibility is the test
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T&, T* xdot) const {
    using std::cos;
    using std::sin;
    xdot[0] = cos(x[2]) - slip_ * x[2];
    xdot[1] = sin(x[2]);
    xdot[2] = u[0];
  }
  template <typename T>
  void PathConstraints(const T*, const T*, const T&, T*) const {}
  template <typename T>
  void TerminalConstraints(const T*, T*) const {}

 private:
  ProblemSpec spec_;
  double slip_;
};

// Every state linear in time between the boundary values, w constant.
GuessFiller LinearGuess(const Car& car) {
  return [&car](VariableLayout* layout) {
    double x0[3] = {0, 0, 0}, xf[3] = {0, 0, 0};
    for (const FixedState& c : car.spec().initial_conditions) x0[c.state] = c.value;
    for (const FixedState& c : car.spec().final_conditions) xf[c.state] = c.value;
    *layout->final_time() = kT;
    for (int n = 0; n < layout->grid(0).num_nodes(); ++n) {
      const double tau = layout->grid(0).node_tau[n];
      for (int i = 0; i < 3; ++i) layout->state(0, n)[i] = x0[i] + tau * (xf[i] - x0[i]);
    }
    for (int p = 0; p < layout->num_control_points(); ++p)
      layout->control(p)[0] = (xf[2] - x0[2]) / kT;
  };
}

const Car kWeave(4.0, 0.0, 0.0);
// The neighbour: 4 m along, 2 m left, heading 1 rad. Its linear guess gives a feasible
// first stage, and from there one step reaches (4, 0, 0). Measured on this mesh: the
// linear guesses to (4, 2, 0) and (4, 4, 0) stall; from the solved (6, 2, 0) and
// (6, 4, 0) every step down to 1/8 stalls (another branch of weaves).
const Car kWeaveLeft(4.0, 2.0, 1.0);
const Scheme kScheme = StandardScheme(1, 6);

HomotopySettings FirstStageSettings() {
  HomotopySettings s;
  s.max_steps = 1;
  s.feasibility_iterations = 200;
  return s;
}

// The neighbour solved by the staged solve itself, from its linear guess.
BoundaryNeighbour SolvedNeighbour(int* calls) {
  return {
      "left weave", [calls](const Scheme& scheme, const HomotopySettings& settings,
                            const std::function<void(const HomotopyStep&)>& progress) {
        ++*calls;
        StagedSolution s =
            SolveStaged(StagedProblem<Car>{kWeaveLeft, LinearGuess(kWeaveLeft), scheme},
                        nullptr, settings, progress);
        return NeighbourPoint{std::move(s.layout), s.result.feasible,
                              s.result.solver_iterations};
      }};
}

struct CarRun {
  StagedSolution solution;
  std::vector<std::string> stages;
};

CarRun SolveFromGuess(const StagedProblem<Car>& p,
                      const HomotopySettings& settings = FirstStageSettings()) {
  CarRun r;
  r.solution = SolveStaged(p, nullptr, settings, [&r](const HomotopyStep& s) {
    r.stages.push_back(s.stage + (s.feasible ? " feasible" : " not feasible"));
  });
  return r;
}

const double* FinalState(const VariableLayout& l) {
  return l.state(0, l.grid(0).num_nodes() - 1);
}

TEST(BoundaryContinuation, SolvesWhatTheGuessAloneDoesNot) {
  const StagedProblem<Car> alone{kWeave, LinearGuess(kWeave), kScheme};
  const CarRun without = SolveFromGuess(alone);
  ASSERT_FALSE(without.solution.result.feasible)
      << "the guess alone solves it: no test of the continuation";

  int calls = 0;
  StagedProblem<Car> p = alone;
  p.neighbour = SolvedNeighbour(&calls);
  const CarRun with = SolveFromGuess(p);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(with.solution.result.feasible) << with.solution.result.message;
  ASSERT_GE(with.stages.size(), 4u);
  EXPECT_EQ(with.stages.front(), "feasibility not feasible");
  EXPECT_EQ(with.stages[1], "left weave feasibility feasible");
  EXPECT_EQ(with.stages[2].rfind("bc continuation 1 (1)", 0), 0u) << with.stages[2];
  EXPECT_EQ(with.stages.back(), "seeded feasible");
  EXPECT_NE(with.solution.result.message.find(
                "restarted from boundary-condition continuation from the left weave"),
            std::string::npos)
      << with.solution.result.message;
  // At the problem's boundary values, not the neighbour's, and it weaves.
  const VariableLayout& l = *with.solution.layout;
  EXPECT_EQ(FinalState(l)[0], 4.0);
  EXPECT_EQ(FinalState(l)[1], 0.0);
  EXPECT_EQ(FinalState(l)[2], 0.0);
  double largest_heading = 0;
  for (int n = 0; n < l.grid(0).num_nodes(); ++n)
    largest_heading = std::max(largest_heading, std::abs(l.state(0, n)[2]));
  EXPECT_GT(largest_heading, 1.0);
}

TEST(BoundaryContinuation, StepsAreHalvedAfterAFailureAndEndAtTheTarget) {
  // From the straight drive (px(T) = 10, theta = 0) the symmetry is never broken: every
  // try stalls, the step halves down to 1/8 and the layout keeps the straight drive.
  const Car straight(kT, 0, 0);
  std::unique_ptr<VariableLayout> layout = MakeLayout(straight.spec(), kScheme);
  LinearGuess(straight)(layout.get());
  std::vector<std::string> stages;
  const ContinuationOutcome c = ContinueBoundaryConditions(
      kWeave, layout.get(), internal::FirstStageOnly(FirstStageSettings()),
      [&stages](const HomotopyStep& s) { stages.push_back(s.stage); }, {3, 6});
  EXPECT_FALSE(c.reached);
  EXPECT_EQ(c.tries, 4);  // 1, 1/2, 1/4, 1/8 of the way
  EXPECT_TRUE(c.fractions.empty());
  ASSERT_EQ(stages.size(), 4u);
  EXPECT_EQ(stages[0], "bc continuation 1 (1)");
  EXPECT_EQ(stages[3], "bc continuation 4 (0.125)");
  EXPECT_EQ(FinalState(*layout)[0], kT);

  // From the left weave it reaches the target, every feasible fraction above the last.
  std::unique_ptr<VariableLayout> left = MakeLayout(kWeaveLeft.spec(), kScheme);
  LinearGuess(kWeaveLeft)(left.get());
  const ContinuationOutcome d = ContinueBoundaryConditions(
      kWeave, left.get(), internal::FirstStageOnly(FirstStageSettings()), nullptr);
  ASSERT_TRUE(d.reached) << d.Describe();
  EXPECT_EQ(d.fractions.back(), 1.0);
  for (size_t i = 1; i < d.fractions.size(); ++i)
    EXPECT_GT(d.fractions[i], d.fractions[i - 1]);
  EXPECT_EQ(internal::BoundaryValueDistance(kWeave.spec(), *left), 0.0);
}

TEST(BoundaryContinuation, AWarmStartAtOtherBoundaryValuesIsMovedToTheProblems) {
  // A warm start holding the left weave's boundary values (its linear guess, not
  // solved: a warm start need not be feasible): SolveStaged moves them to the
  // problem's before its first stage.
  std::unique_ptr<VariableLayout> start = MakeLayout(kWeaveLeft.spec(), kScheme);
  LinearGuess(kWeaveLeft)(start.get());
  const StagedProblem<Car> p{kWeave, LinearGuess(kWeave), kScheme};
  std::vector<std::string> stages;
  const StagedSolution s =
      SolveStaged(p, std::move(start), FirstStageSettings(),
                  [&stages](const HomotopyStep& step) { stages.push_back(step.stage); });
  EXPECT_TRUE(s.result.feasible) << s.result.message;
  ASSERT_GE(stages.size(), 2u);
  EXPECT_EQ(stages.front().rfind("bc continuation 1 (", 0), 0u) << stages.front();
  EXPECT_EQ(stages.back(), "feasibility");
  EXPECT_EQ(s.result.message.rfind(
                "boundary-condition continuation from the start's boundary values", 0),
            0u)
      << s.result.message;
  EXPECT_EQ(FinalState(*s.layout)[1], 0.0);
}

// 12 m in 10 s at speed 1 cannot be driven: no guess, and no continuation from the left
// weave, gets there; continuation stops part of the way, at a point that meets the
// dynamics at nearer boundary values.
const Car kTooFar(12.0, 0.0, 0.0);

// px(T) - px(0) as the diagnosis needs it (the fixed values where it names neither).
double DrivenDistance(const InfeasibilityDiagnosis& d) {
  double start = 0, end = 12;
  for (const InfeasibilityFinding& f : d.findings) {
    if (f.quantity == "px(0)") start = f.needed;
    if (f.quantity == "px(T)") end = f.needed;
  }
  return end - start;
}

TEST(BoundaryContinuation, AnUnreachableTargetIsDiagnosedInTheCarsReach) {
  int calls = 0;
  StagedProblem<Car> p{kTooFar, LinearGuess(kTooFar), kScheme};
  p.neighbour = SolvedNeighbour(&calls);
  const CarRun r = SolveFromGuess(p);
  ASSERT_FALSE(r.solution.result.feasible);
  EXPECT_EQ(calls, 1);
  const InfeasibilityDiagnosis& d = r.solution.result.diagnosis;
  ASSERT_TRUE(d.ran);
  EXPECT_TRUE(d.dynamics_met) << d.Summary();
  // The car drives at most 10 m: px(T) - px(0) must come down from 12 to 10 (the relaxed
  // solve shares the 2 m between the two ends), and no further.
  EXPECT_LE(DrivenDistance(d), kT + 1e-3) << d.Summary();
  EXPECT_GE(DrivenDistance(d), kT - 1e-2) << d.Summary();
  // From the stalled guess it met the dynamics: no second start.
  EXPECT_EQ(r.solution.result.message.find("from the nearest point reached"),
            std::string::npos)
      << r.solution.result.message;
}

TEST(BoundaryContinuation, AnInconclusiveDiagnosisIsRedoneFromWhereContinuationStopped) {
  // One relaxed iteration does not bring the stalled linear guess (defects 0.1) to the
  // dynamics; continuation's last point meets them already, so the second start does.
  int calls = 0;
  StagedProblem<Car> p{kTooFar, LinearGuess(kTooFar), kScheme};
  p.neighbour = SolvedNeighbour(&calls);
  HomotopySettings settings = FirstStageSettings();
  settings.diagnosis.max_iterations = 1;
  const CarRun r = SolveFromGuess(p, settings);
  ASSERT_FALSE(r.solution.result.feasible);
  bool continued_part_way = false;
  for (const std::string& stage : r.stages)
    if (stage.rfind("bc continuation", 0) == 0 &&
        stage.find("not feasible") == std::string::npos)
      continued_part_way = true;
  ASSERT_TRUE(continued_part_way) << "continuation never got part of the way: no test";
  const InfeasibilityDiagnosis& d = r.solution.result.diagnosis;
  ASSERT_TRUE(d.ran);
  EXPECT_TRUE(d.dynamics_met) << d.Summary();
  EXPECT_NE(r.solution.result.message.find("from the nearest point reached"),
            std::string::npos)
      << r.solution.result.message;
  // A local answer, about where continuation stopped: short of the target.
  EXPECT_LT(DrivenDistance(d), 12.0) << d.Summary();
}

// Model continuation (StagedProblem::easier_models): the weave the guess alone does not
// solve is solved from the slipping car's point; each model is named in the progress
// table and the message, the iterations add up, and the point is the problem's.
TEST(ModelContinuation, SolvesFromTheEasierModelsPoint) {
  const StagedProblem<Car> alone{kWeave, LinearGuess(kWeave), kScheme};
  const CarRun without = SolveFromGuess(alone);
  ASSERT_FALSE(without.solution.result.feasible)
      << "the guess alone solves it: no test of the continuation";

  StagedProblem<Car> p = alone;
  p.easier_models = {{"slip=0.5", std::make_shared<Car>(4.0, 0.0, 0.0, 0.5)},
                     {"slip=0.1", std::make_shared<Car>(4.0, 0.0, 0.0, 0.1)}};
  const CarRun with = SolveFromGuess(p);
  ASSERT_TRUE(with.solution.result.feasible) << with.solution.result.message;
  ASSERT_EQ(with.stages.size(), 3u);
  EXPECT_EQ(with.stages[0], "slip=0.5 feasibility feasible");
  EXPECT_EQ(with.stages[1], "slip=0.1 feasibility feasible");
  EXPECT_EQ(with.stages[2], "feasibility feasible");
  EXPECT_EQ(with.solution.result.message.rfind("model continuation (slip=0.5 px(T) 4.0000, "
                                                "slip=0.1 px(T) 4.0000, ",
                                                0),
            0u)
      << with.solution.result.message;
  int iterations = 0;
  for (const HomotopyStep& s : with.solution.result.steps) iterations += s.iterations;
  EXPECT_GT(with.solution.result.solver_iterations, iterations);  // the easier models'
  // Feasible for the problem itself, checked on a transcription built afresh.
  VariableLayout l = *with.solution.layout;
  const std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(l);
  const Transcription t = BuildTranscription(kWeave, *map, &l, TranscriptionOptions{});
  EXPECT_TRUE(CheckFeasibility(t).feasible(1e-6, 1e-6));
}

// A stop requested during an easier model's solve ends the continuation there and
// returns that model's point (a crash before: the feasible point had been moved out of
// the solution returned), not feasible for the problem, and says so.
TEST(ModelContinuation, AStopDuringAnEasierModelReturnsItsPoint) {
  StagedProblem<Car> p{kWeave, LinearGuess(kWeave), kScheme};
  p.easier_models = {{"slip=0.5", std::make_shared<Car>(4.0, 0.0, 0.0, 0.5)},
                     {"slip=0.1", std::make_shared<Car>(4.0, 0.0, 0.0, 0.1)}};
  int steps = 0;
  HomotopySettings settings = FirstStageSettings();
  settings.stop_requested = [&steps] { return steps >= 1; };
  const StagedSolution s =
      SolveStaged(p, nullptr, settings, [&steps](const HomotopyStep&) { ++steps; });
  ASSERT_NE(s.layout, nullptr);
  EXPECT_FALSE(s.result.feasible);
  EXPECT_EQ(s.result.message.rfind("model continuation interrupted at slip=0.5; ", 0), 0u)
      << s.result.message;
  EXPECT_EQ(steps, 1);
  // The slipping car's feasible point, checked on a transcription of that car.
  VariableLayout l = *s.layout;
  const std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(l);
  const Transcription t =
      BuildTranscription(*p.easier_models[0].problem, *map, &l, TranscriptionOptions{});
  EXPECT_TRUE(CheckFeasibility(t).feasible(1e-6, 1e-6));
}

// An easier model that finds no feasible point ends the continuation: the problem is
// solved from the last feasible point, here the guess (and so stalls, as alone).
TEST(ModelContinuation, AnEasierModelWithoutAFeasiblePointEndsIt) {
  StagedProblem<Car> p{kWeave, LinearGuess(kWeave), kScheme};
  p.easier_models = {{"stuck", std::make_shared<Car>(4.0, 0.0, 0.0, 0.0)},
                     {"slip=0.5", std::make_shared<Car>(4.0, 0.0, 0.0, 0.5)}};
  const CarRun r = SolveFromGuess(p);
  EXPECT_FALSE(r.solution.result.feasible);
  ASSERT_GE(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0], "stuck feasibility not feasible");
  for (const std::string& s : r.stages) EXPECT_EQ(s.find("slip"), std::string::npos) << s;
  EXPECT_EQ(r.solution.result.message.rfind("model continuation (stuck no feasible point, ", 0),
            0u)
      << r.solution.result.message;
}

}  // namespace
}  // namespace ttc
