#include "problems/hl20/hl20_solve.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "src/transcription/mesh_resample.h"

namespace ttc::hl20 {

namespace {

// The paper's boundary value of `state` at that end, if the paper fixes it.
std::optional<double> PaperValue(int state, bool at_end) {
  static const Hl20Problem paper;
  const ProblemSpec& spec = paper.spec();
  for (const FixedState& c : at_end ? spec.final_conditions : spec.initial_conditions)
    if (c.state == state) return c.value;
  return std::nullopt;
}

// The setup with the paper's boundary values; nullopt when it has them already, or one
// is outside the setup's bounds (then it is no neighbour of this problem).
std::optional<Hl20Setup> PaperNeighbour(const Hl20Setup& setup) {
  Hl20Setup n = setup;
  ProblemSpec& spec = n.problem.mutable_spec();
  bool differs = false;
  for (const auto& [conditions, at_end] : {std::pair{&spec.initial_conditions, false},
                                           std::pair{&spec.final_conditions, true}}) {
    for (FixedState& c : *conditions) {
      const std::optional<double> v = PaperValue(c.state, at_end);
      if (!v || *v == c.value) continue;
      const ScalarBounds& b = spec.state(c.state).bounds;
      if (*v < b.lower || *v > b.upper) return std::nullopt;
      c.value = *v;
      differs = true;
    }
  }
  if (!differs) return std::nullopt;
  return n;
}

StagedProblem<Hl20Problem> MakeStagedProblemWithoutNeighbour(const Hl20Setup& setup) {
  const ProblemSpec& spec = setup.problem.spec();
  // The file's guess as written: with its ends replaced by the boundary values
  // (WithBoundaryValues) the final-heading-30 and initial-heading-30 cases stalled on
  // 6/24, which converge from it as written (docs/approach-family.md).
  auto guess = std::make_shared<Hl20Guess>(setup.guess);
  StagedProblem<Hl20Problem> p{
      setup.problem, [guess](VariableLayout* layout) { FillGuess(*guess, layout); },
      setup.scheme};
  // The geometric guess as the fallback start: the linear one is kept first because it
  // is what the paper's case was tuned on (docs/approach-family.md).
  if (std::optional<TrackGuess> track = TrackGuess::Make(setup.guess, spec)) {
    auto shared = std::make_shared<TrackGuess>(std::move(*track));
    p.alternatives.push_back(
        {"track guess", [shared](VariableLayout* layout) { shared->Fill(layout); }});
  }
  return p;
}

}  // namespace

StagedProblem<Hl20Problem> MakeStagedProblem(const Hl20Setup& setup) {
  StagedProblem<Hl20Problem> p = MakeStagedProblemWithoutNeighbour(setup);
  for (double e : setup.abs_continuation_deg) {
    char name[32];
    std::snprintf(name, sizeof name, "e=%g", e);
    p.easier_models.push_back(
        {name, std::make_shared<Hl20Problem>(setup.problem.WithAbsSmoothing(e))});
  }
  if (std::optional<Hl20Setup> paper = PaperNeighbour(setup)) {
    auto shared = std::make_shared<Hl20Setup>(std::move(*paper));
    p.neighbour.name = "paper's case";
    p.neighbour.solve = [shared](
                            const Scheme& scheme, const HomotopySettings& settings,
                            const std::function<void(const HomotopyStep&)>& progress) {
      Hl20Setup on_scheme = *shared;
      on_scheme.scheme = scheme;
      StagedSolution s = SolveStaged(MakeStagedProblemWithoutNeighbour(on_scheme),
                                     nullptr, settings, progress);
      return NeighbourPoint{std::move(s.layout), s.result.feasible,
                            s.result.solver_iterations};
    };
  }
  return p;
}

std::string FormatHl20Value(const std::string& quantity, double value) {
  static const std::set<std::string> kAngles = {
      "phi",    "lambda", "gamma",  "psi",   "alpha", "beta", "d_bful",
      "d_bfur", "d_bfll", "d_bflr", "d_wfl", "d_wfr", "d_r"};
  static const std::set<std::string> kRates = {"wx", "wy", "wz", "gamma_rate"};
  char b[48];
  if (kAngles.count(quantity)) {
    // Latitude and longitude differ in the fifth decimal of a degree (~1 m).
    const bool position = quantity == "phi" || quantity == "lambda";
    std::snprintf(b, sizeof b, position ? "%.5f deg" : "%.4g deg", value * kDegPerRad);
  } else if (kRates.count(quantity)) {
    std::snprintf(b, sizeof b, "%.4g deg/s", value * kDegPerRad);
  } else if (quantity == "h") {
    if (std::abs(value) >= 1000)
      std::snprintf(b, sizeof b, "%.4g km", value / 1000);
    else
      std::snprintf(b, sizeof b, "%.4g m", value);
  } else if (quantity == "V" || quantity == "sink_rate") {
    std::snprintf(b, sizeof b, "%.4g m/s", value);
  } else if (quantity == "T") {
    std::snprintf(b, sizeof b, "%.4g s", value);
  } else {
    std::snprintf(b, sizeof b, "%.6g", value);
  }
  return b;
}

namespace {

// A warm start of another mesh is carried onto the one to solve (MakeStartLayout).
bool CarriedFromAnotherMesh(const Hl20Setup& setup, const Hl20Start& start) {
  const Scheme file_scheme = start.warm_start->scheme();
  return file_scheme.segments != setup.scheme.segments ||
         file_scheme.edges != setup.scheme.edges;
}

}  // namespace

std::unique_ptr<VariableLayout> MakeStartLayout(const Hl20Setup& setup,
                                                const Hl20Start& start,
                                                bool keep_file_boundary_values) {
  if (start.warm_start == nullptr)
    return GuessLayout(MakeStagedProblem(setup), setup.scheme);
  const Scheme file_scheme = start.warm_start->scheme();
  std::unique_ptr<VariableLayout> layout = MakeLayout(setup.problem.spec(), setup.scheme);
  if (!CarriedFromAnotherMesh(setup, start)) {
    LoadIntoLayout(*start.warm_start, setup.problem.spec(), layout.get());
  } else {
    // Another mesh: the file's point carried onto this one by its own interpolants
    // (mesh continuation, src/transcription/mesh_resample.h).
    std::unique_ptr<VariableLayout> file_layout =
        MakeLayout(setup.problem.spec(), file_scheme);
    LoadIntoLayout(*start.warm_start, setup.problem.spec(), file_layout.get());
    const std::unique_ptr<CrossGridMap> file_map = MakeCrossGridMap(*file_layout);
    try {
      ResampleLayout(setup.problem, *file_layout, *file_map, layout.get());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--warm-start " + start.warm_start_name + " (" +
                                  file_scheme.Describe() + ") cannot be carried onto " +
                                  setup.scheme.Describe() + ": " + e.what());
    }
  }
  // The problem file's boundary values are what is solved, whatever the file held.
  if (!keep_file_boundary_values)
    ApplyBoundaryConditions(setup.problem.spec(), layout.get());
  return layout;
}

namespace {

// nullptr for the guess: SolveStaged then runs its strategies.
std::unique_ptr<VariableLayout> WarmLayout(const Hl20Setup& setup, const Hl20Start& start,
                                           bool keep_file_boundary_values = false) {
  if (start.warm_start == nullptr) return nullptr;
  return MakeStartLayout(setup, start, keep_file_boundary_values);
}

}  // namespace

// A carried start's first stage (a warm start of another mesh, --fixed-mesh, with the
// objective steps that start from a feasible point: sqp, tangent) is solved under the
// file's V(tf) plus this, in m/s, first by the minimum-norm move onto the mesh's
// constraints (HomotopySettings::first_stage_bound); unbounded only if that fails.
// Measured on the smoothed 6/24 -> 12/48 carry of bench/final_time_scan.py (file 96.82
// m/s): unbounded, the first stage ended at 101.63 and 300 SQP tries reached 97.1117;
// under 98.5 it was feasible at 98.50 in 328 iterations and 300 tries reached 97.0914,
// 97.13 after 100 tries instead of 200; under 97.6 it failed in 800 iterations
// (docs/objective-step.md).
constexpr double kCarriedStartMargin = 2.0;

Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress,
                       const Hl20Start& start, MeshOutcome* mesh,
                       const std::function<void(const MeshPass&)>& pass_done) {
  settings.bracket = setup.bracket;
  settings.first_step = setup.first_step;
  settings.diagnosis.format_value = FormatHl20Value;
  // The warm start's own boundary values: SolveStaged continues from them.
  if (!setup.refine_mesh) {
    std::unique_ptr<VariableLayout> warm = WarmLayout(setup, start, true);
    const bool from_feasible_point =
        settings.objective_step == ObjectiveStepKind::kSqp ||
        settings.objective_step == ObjectiveStepKind::kTangentPredictor;
    if (warm != nullptr && from_feasible_point && CarriedFromAnotherMesh(setup, start)) {
      const auto [group, component] =
          warm->LocateState(setup.problem.spec().objective_state);
      const double carried_objective =
          warm->state(group, warm->grid(group).num_nodes() - 1)[component];
      settings.first_stage_bound = std::min(settings.first_stage_bound,
                                            carried_objective + kCarriedStartMargin);
    }
    return SolveStaged(MakeStagedProblem(setup), std::move(warm), settings, progress);
  }
  RefinedSolution refined =
      SolveRefined(MakeStagedProblem(setup), WarmLayout(setup, start, true), settings,
                   progress, setup.mesh, pass_done);
  if (mesh != nullptr) *mesh = refined;
  return std::move(refined.solution);
}

Hl20Solution SolveHl20WithIpopt(const Hl20Setup& setup, const IpoptSettings& settings,
                                const Hl20Start& start, IpoptOutcome* outcome) {
  return SolveStagedWithIpopt(MakeStagedProblem(setup), WarmLayout(setup, start),
                              start.warm_start_name, settings, outcome);
}

}  // namespace ttc::hl20
