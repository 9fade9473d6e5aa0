// The HL-20's side of the staged solve (problems/hl20/hl20_solve.h): the diagnosis'
// units, the paper's case as the neighbour of a variant, and a few variants of the
// approach family (bench/family_bench.py) from the guess on a small mesh.
#include "problems/hl20/hl20_solve.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "problems/hl20/hl20_problem_file.h"
#include "src/io/solution_file.h"
#include "src/io/solution_reader.h"
#include "src/solve/feasibility.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"
#include "src/transcription/variable_layout.h"

namespace ttc::hl20 {
namespace {

Hl20Setup PaperSetup() {
  return ReadHl20ProblemFile(std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json");
}

// As bench/family_bench.py makes them: headings in deg, end-point offsets in deg.
Hl20Setup Variant(double psi0_deg, double psif_deg, double dphi_deg, double dlambda_deg) {
  Hl20Setup setup = PaperSetup();
  ProblemSpec& spec = setup.problem.mutable_spec();
  for (FixedState& f : spec.initial_conditions)
    if (f.state == kPsi) f.value = psi0_deg * kRadPerDeg;
  for (FixedState& f : spec.final_conditions) {
    if (f.state == kPsi) f.value = psif_deg * kRadPerDeg;
    if (f.state == kPhi) f.value += dphi_deg * kRadPerDeg;
    if (f.state == kLambda) f.value += dlambda_deg * kRadPerDeg;
  }
  return setup;
}

TEST(FormatHl20Value, AnglesInDegreesAltitudeInKmOrM) {
  EXPECT_EQ(FormatHl20Value("h", 35200.0), "35.2 km");
  EXPECT_EQ(FormatHl20Value("h", 10000.0), "10 km");
  EXPECT_EQ(FormatHl20Value("h", 12.5), "12.5 m");
  EXPECT_EQ(FormatHl20Value("psi", M_PI), "180 deg");
  EXPECT_EQ(FormatHl20Value("alpha", 15 * kRadPerDeg), "15 deg");
  EXPECT_EQ(FormatHl20Value("lambda", 0.348987), "19.99548 deg");
  EXPECT_EQ(FormatHl20Value("wx", 5 * kRadPerDeg), "5 deg/s");
  EXPECT_EQ(FormatHl20Value("V", 99.07), "99.07 m/s");
  EXPECT_EQ(FormatHl20Value("T", 142.5), "142.5 s");
  EXPECT_EQ(FormatHl20Value("e1", 0.5), "0.5");
}

TEST(MakeStagedProblem, TheNeighbourOfAVariantIsThePapersCase) {
  EXPECT_FALSE(MakeStagedProblem(PaperSetup()).neighbour.solve)
      << "the paper's case is its own neighbour";
  const StagedProblem<Hl20Problem> p = MakeStagedProblem(Variant(0, 180, 0, 0));
  ASSERT_TRUE(p.neighbour.solve);
  EXPECT_EQ(p.neighbour.name, "paper's case");
}

// The approach family on small fixed meshes: each variant behaves as it does on 6/24 in
// docs/approach-family.md (the mesh of each measured there, section "In ctest"). Default
// homotopy settings (as `ttc solve`), the mesh as given (no refinement, whatever the
// problem file's `mesh` section says).
struct FamilyRun {
  Hl20Setup setup;
  Hl20Solution solution;
  std::vector<std::string> stages;  // "<stage> feasible" / "<stage> not feasible"
};

FamilyRun SolveFamilyVariant(Hl20Setup setup, int segments, int ratio) {
  setup.scheme = TwoTimescaleScheme(2, segments, ratio);
  setup.refine_mesh = false;
  FamilyRun run;
  run.solution = SolveHl20(setup, HomotopySettings{}, [&run](const HomotopyStep& step) {
    run.stages.push_back(step.stage + (step.feasible ? " feasible" : " not feasible"));
  });
  run.setup = std::move(setup);
  const HomotopyResult& r = run.solution.result;
  std::cout << "V(tf) " << r.objective << ", " << r.solver_iterations
            << " iterations: " << r.message << "\n";
  return run;
}

// Where `stage` first is in the progress table, or -1.
int StageIndex(const FamilyRun& run, const std::string& stage) {
  const auto it = std::find(run.stages.begin(), run.stages.end(), stage);
  return it == run.stages.end() ? -1 : static_cast<int>(it - run.stages.begin());
}

bool HasStage(const FamilyRun& run, const std::string& stage) {
  return StageIndex(run, stage) >= 0;
}

std::string Stages(const FamilyRun& run) {
  std::string s;
  for (const std::string& stage : run.stages) s += stage + "; ";
  return s;
}

// A converged run's point is feasible by a transcription built afresh on a copy of it
// (not only by the homotopy's own report), under the objective value it reports, and it
// holds the variant's boundary values (not some neighbour's).
void ExpectConvergedAndFeasibleAfresh(const FamilyRun& run) {
  const HomotopyResult& r = run.solution.result;
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.feasible) << r.message;
  const HomotopySettings tolerances;
  VariableLayout layout = *run.solution.layout;
  const std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(layout);
  double bound = r.objective + tolerances.violation_tolerance;
  TranscriptionOptions options;
  options.objective_upper_bound = &bound;
  const Transcription t = BuildTranscription(run.setup.problem, *map, &layout, options);
  const FeasibilityReport report = CheckFeasibility(t);
  EXPECT_TRUE(report.feasible_under_bound(tolerances.defect_tolerance,
                                          tolerances.violation_tolerance))
      << "defect " << report.defect.value << " at " << report.defect.where << ", path "
      << report.path.value << ", terminal " << report.terminal.value << ", bound "
      << report.bound.value << " at " << report.bound.where;
  const ProblemSpec& spec = run.setup.problem.spec();
  for (const auto& [conditions, at_end] : {std::pair{&spec.initial_conditions, false},
                                           std::pair{&spec.final_conditions, true}}) {
    for (const FixedState& c : *conditions) {
      const VariableLayout::StateLocation w = layout.LocateState(c.state);
      const int node = at_end ? layout.grid(w.group).num_nodes() - 1 : 0;
      EXPECT_NEAR(layout.state(w.group, node)[w.component], c.value, 1e-12)
          << spec.state(c.state).name << (at_end ? "(T)" : "(0)");
    }
  }
}

// Model continuation through the model with |x| smoothed to e = 1 deg (docs/kinks.md),
// the paper's case on the fixed 6/24 mesh: the exact model's point is reached from the
// smoothed model's, is feasible for the exact model (afresh), and is well below the
// exact model's own homotopy from the guess (measured 97.87 against 98.95 m/s, f316600;
// the margin asserted is half that gap).
// A warm start of another mesh is carried onto the mesh to solve by the file's own
// interpolants: at the nodes the two meshes share the values are the file's (the
// quintic Hermite weights are 1 and 0 there), and so is T.
TEST(MakeStartLayout, CarriesAFileOfAnotherMeshOntoTheMeshToSolve) {
  Hl20Setup setup = PaperSetup();
  setup.scheme = TwoTimescaleScheme(2, 3, 2);
  const std::unique_ptr<VariableLayout> coarse = MakeStartLayout(setup, {});  // the guess
  const SolutionData file = ParseSolution(SolutionJson(
      setup.problem.spec(), setup.scheme, *coarse, false, "touchdown_velocity", {}, {}));
  setup.scheme = TwoTimescaleScheme(2, 6, 2);
  const std::unique_ptr<VariableLayout> fine =
      MakeStartLayout(setup, Hl20Start{&file, "coarse"}, true);
  EXPECT_EQ(fine->grid(1).num_nodes(), 2 * 12 + 1);
  EXPECT_DOUBLE_EQ(*fine->final_time(), *coarse->final_time());
  int shared = 0;
  for (int g = 0; g < coarse->num_groups(); ++g) {
    for (int n = 0; n < coarse->grid(g).num_nodes(); ++n) {
      const double tau = coarse->grid(g).node_tau[n];
      for (int m = 0; m < fine->grid(g).num_nodes(); ++m) {
        if (std::abs(fine->grid(g).node_tau[m] - tau) > 1e-12) continue;
        ++shared;
        for (int i = 0; i < coarse->num_states(g); ++i)
          EXPECT_NEAR(fine->state(g, m)[i], coarse->state(g, n)[i],
                      1e-12 * std::max(1.0, std::abs(coarse->state(g, n)[i])))
              << "group " << g << " node " << n << " state " << i;
      }
    }
  }
  EXPECT_EQ(shared, 7 + 13);  // every node of 3/6
}

// A carried start with the SQP steps (a 3/12 file onto 6/24, the mesh as given): the
// first stage is the minimum-norm move onto the new mesh's constraints, then, if that is
// not feasible, the Levenberg-Marquardt stage under the file's V(tf) plus the margin
// (kCarriedStartMargin, 2 m/s); the first feasible point is below that bound. Without
// the rule the first stage is the unbounded LM stage.
TEST(SolveHl20, ACarriedSqpStartsFirstStageIsHeldUnderTheFilesVtfPlusAMargin) {
  Hl20Setup setup = PaperSetup();
  setup.scheme = TwoTimescaleScheme(2, 3, 4);
  setup.refine_mesh = false;
  HomotopySettings sqp;
  sqp.objective_step = ObjectiveStepKind::kSqp;
  sqp.tangent.finish_steps = 5;
  const Hl20Solution coarse = SolveHl20(setup, sqp, nullptr);
  ASSERT_TRUE(coarse.result.feasible) << coarse.result.message;
  const SolutionData file =
      ParseSolution(SolutionJson(setup.problem.spec(), setup.scheme, *coarse.layout, false,
                                 "touchdown_velocity", {}, {}));
  setup.scheme = TwoTimescaleScheme(2, 6, 4);
  sqp.tangent.finish_steps = 1;
  std::vector<HomotopyStep> steps;
  SolveHl20(setup, sqp, [&steps](const HomotopyStep& s) { steps.push_back(s); },
            Hl20Start{&file, "3/12"});
  ASSERT_FALSE(steps.empty());
  EXPECT_EQ(steps[0].stage, "projection");
  const double bound = coarse.result.objective + 2.0;
  const auto first_feasible = std::find_if(steps.begin(), steps.end(),
                                           [](const HomotopyStep& s) { return s.feasible; });
  ASSERT_NE(first_feasible, steps.end());
  EXPECT_LE(first_feasible->objective, bound + 1e-6)
      << first_feasible->stage << " from " << coarse.result.objective;
  for (auto s = steps.begin(); s != first_feasible; ++s)
    if (s->stage == "feasibility") EXPECT_NEAR(s->target, bound, 1e-9) << "the first";
}

TEST(Hl20ModelContinuation, ThroughE1LowersVtfOfThePapersCaseOn6x24) {
  const FamilyRun alone = SolveFamilyVariant(PaperSetup(), 6, 4);
  ExpectConvergedAndFeasibleAfresh(alone);
  Hl20Setup setup = PaperSetup();
  setup.abs_continuation_deg = {1.0};
  const FamilyRun through = SolveFamilyVariant(setup, 6, 4);
  ExpectConvergedAndFeasibleAfresh(through);
  EXPECT_EQ(through.setup.problem.vehicle().abs_smoothing_deg, 0.0);
  ASSERT_FALSE(through.stages.empty());
  EXPECT_EQ(through.stages.front(), "e=1 feasibility feasible") << Stages(through);
  EXPECT_EQ(through.solution.result.message.rfind("model continuation (e=1 V(T) ", 0), 0u)
      << through.solution.result.message;
  EXPECT_LT(through.solution.result.objective, alone.solution.result.objective - 0.5);
}

// Final heading 0 deg (psif0), 3/12: as on 6/24 the first stage from the linear guess
// stalls and the track guess's is feasible (on 4/16 it goes to boundary-condition
// continuation instead, so 3/12 it is).
TEST(Hl20Family, FinalHeading0StallsFromTheLinearGuessAndStartsFromTheTrackGuess) {
  const FamilyRun run = SolveFamilyVariant(Variant(0, 0, 0, 0), 3, 4);
  ASSERT_GE(run.stages.size(), 3u);
  EXPECT_EQ(run.stages[0], "feasibility not feasible");
  const int track = StageIndex(run, "track guess feasibility feasible");
  EXPECT_GT(track, 0) << Stages(run);
  EXPECT_GT(StageIndex(run, "seeded feasible"), track) << Stages(run);
  EXPECT_FALSE(HasStage(run, "paper's case feasibility feasible"))
      << "the track guess should have sufficed: " << Stages(run);
  EXPECT_NE(run.solution.result.message.find(
                "first stage stalled from the guess, restarted from the track guess"),
            std::string::npos)
      << run.solution.result.message;
  ExpectConvergedAndFeasibleAfresh(run);
}

// The named cases: one call from the guess, whose first stage is feasible.
TEST(Hl20Family, InitialHeading30ConvergesFromTheGuess) {
  const FamilyRun run = SolveFamilyVariant(Variant(30, 90, 0, 0), 3, 4);
  ASSERT_FALSE(run.stages.empty());
  EXPECT_EQ(run.stages[0], "feasibility feasible");
  ExpectConvergedAndFeasibleAfresh(run);
}

TEST(Hl20Family, FinalHeading30ConvergesFromTheGuess) {
  const FamilyRun run = SolveFamilyVariant(Variant(0, 30, 0, 0), 3, 4);
  ASSERT_FALSE(run.stages.empty());
  EXPECT_EQ(run.stages[0], "feasibility feasible");
  ExpectConvergedAndFeasibleAfresh(run);
}

// psi0_30_psif150, continuation's case on 6/24, converges from the guess on 3/12 and
// 4/16; final heading 150 deg (psif150) is the small-mesh case for it: on 3/12 neither
// guess gives a feasible first stage, the paper's case does, and its boundary values
// are moved to the variant's (the whole way, one step, when measured).
TEST(Hl20Family, FinalHeading150ConvergesThroughBoundaryConditionContinuation) {
  const FamilyRun run = SolveFamilyVariant(Variant(0, 150, 0, 0), 3, 4);
  ASSERT_GE(run.stages.size(), 4u);
  EXPECT_EQ(run.stages[0], "feasibility not feasible");
  EXPECT_TRUE(HasStage(run, "track guess feasibility not feasible")) << Stages(run);
  EXPECT_FALSE(HasStage(run, "track guess feasibility feasible")) << Stages(run);
  const int paper = StageIndex(run, "paper's case feasibility feasible");
  EXPECT_GT(paper, 0) << Stages(run);
  const auto reached = std::find_if(run.stages.begin(), run.stages.end(), [](auto& s) {
    return s.rfind("bc continuation ", 0) == 0 &&
           s.find(" (1) feasible") != std::string::npos;
  });
  ASSERT_NE(reached, run.stages.end())
      << "no continuation step reached the variant: " << Stages(run);
  const int continued = static_cast<int>(reached - run.stages.begin());
  EXPECT_GT(continued, paper) << Stages(run);
  EXPECT_GT(StageIndex(run, "seeded feasible"), continued) << Stages(run);
  EXPECT_NE(run.solution.result.message.find(
                "restarted from boundary-condition continuation from the paper's case"),
            std::string::npos)
      << run.solution.result.message;
  ExpectConvergedAndFeasibleAfresh(run);
}

// The end point 0.05 deg west of the paper's (dlam-0.05), 4/16 (3/12 converges through
// the track guess): no feasible point from any start, and the diagnosis, as on 6/24,
// names the longitudes first: both ends must move apart (lambda(0) west, lambda(T)
// east), shown in degrees. How far is the mesh's (0.0043 deg here, 0.0045 on 6/24, and
// 0.0015 on 4/16 from the bench's file, whose 20.05 deg rounds differently): checked to
// be above 1e-4 deg (the report threshold, 1e-3 of lambda's 1e-3 rad scale, is 5.7e-5
// deg) and below 0.05 deg, the way back to the paper's end point, which is reachable.
TEST(Hl20Family, EndPointTooCloseIsDiagnosedByTheLongitudes) {
  const FamilyRun run = SolveFamilyVariant(Variant(0, 90, 0, -0.05), 4, 4);
  const HomotopyResult& r = run.solution.result;
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.feasible);
  ASSERT_TRUE(r.diagnosis.ran) << r.message;
  EXPECT_TRUE(r.diagnosis.dynamics_met) << r.diagnosis.max_scaled_defect;
  ASSERT_GE(r.diagnosis.findings.size(), 2u) << r.message;
  const InfeasibilityFinding* lambda0 = nullptr;
  const InfeasibilityFinding* lambda_t = nullptr;
  for (int i = 0; i < 2; ++i) {
    const InfeasibilityFinding& f = r.diagnosis.findings[i];
    if (f.kind == "initial condition" && f.quantity == "lambda(0)") lambda0 = &f;
    if (f.kind == "final condition" && f.quantity == "lambda(T)") lambda_t = &f;
  }
  ASSERT_NE(lambda0, nullptr) << "largest two findings: " << r.diagnosis.Summary(2);
  ASSERT_NE(lambda_t, nullptr) << "largest two findings: " << r.diagnosis.Summary(2);
  const double west_deg = (lambda0->limit - lambda0->needed) * kDegPerRad;
  const double east_deg = (lambda_t->needed - lambda_t->limit) * kDegPerRad;
  EXPECT_GT(west_deg, 1e-4);
  EXPECT_LT(west_deg, 0.05);
  EXPECT_GT(east_deg, 1e-4);
  EXPECT_LT(east_deg, 0.05);
  EXPECT_NEAR(lambda_t->limit * kDegPerRad, 20.05, 1e-9);
  EXPECT_EQ(lambda0->text.rfind("lambda(0) would need ", 0), 0u) << lambda0->text;
  EXPECT_NE(lambda0->text.find(" deg; it is fixed at 20.00000 deg"), std::string::npos)
      << lambda0->text;
  EXPECT_NE(lambda_t->text.find(" deg; it is fixed at 20.05000 deg"), std::string::npos)
      << lambda_t->text;
  EXPECT_NE(r.message.find(lambda0->text), std::string::npos) << r.message;
  EXPECT_TRUE(HasStage(run, "track guess feasibility not feasible")) << Stages(run);
}

}  // namespace
}  // namespace ttc::hl20
