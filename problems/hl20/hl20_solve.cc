#include "problems/hl20/hl20_solve.h"

#include <memory>
#include <optional>
#include <stdexcept>

namespace ttc::hl20 {

StagedProblem<Hl20Problem> MakeStagedProblem(const Hl20Setup& setup) {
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

std::unique_ptr<VariableLayout> MakeStartLayout(const Hl20Setup& setup,
                                                const Hl20Start& start) {
  if (start.warm_start == nullptr)
    return GuessLayout(MakeStagedProblem(setup), setup.scheme);
  const Scheme file_scheme = start.warm_start->scheme();
  if (file_scheme.segments != setup.scheme.segments ||
      file_scheme.edges != setup.scheme.edges) {
    throw std::invalid_argument("--warm-start " + start.warm_start_name +
                                ": its scheme (" + file_scheme.Describe() +
                                ") is not the one to solve (" + setup.scheme.Describe() +
                                ")");
  }
  std::unique_ptr<VariableLayout> layout = MakeLayout(setup.problem.spec(), setup.scheme);
  LoadIntoLayout(*start.warm_start, setup.problem.spec(), layout.get());
  // The problem file's boundary values are what is solved, whatever the file held.
  ApplyBoundaryConditions(setup.problem.spec(), layout.get());
  return layout;
}

namespace {

// nullptr for the guess: SolveStaged then runs its strategies.
std::unique_ptr<VariableLayout> WarmLayout(const Hl20Setup& setup,
                                           const Hl20Start& start) {
  if (start.warm_start == nullptr) return nullptr;
  return MakeStartLayout(setup, start);
}

}  // namespace

Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress,
                       const Hl20Start& start, MeshOutcome* mesh,
                       const std::function<void(const MeshPass&)>& pass_done) {
  settings.bracket = setup.bracket;
  settings.first_step = setup.first_step;
  if (!setup.refine_mesh) {
    return SolveStaged(MakeStagedProblem(setup), WarmLayout(setup, start), settings,
                       progress);
  }
  RefinedSolution refined =
      SolveRefined(MakeStagedProblem(setup), WarmLayout(setup, start), settings, progress,
                   setup.mesh, pass_done);
  if (mesh != nullptr) *mesh = refined;
  return std::move(refined.solution);
}

Hl20Solution SolveHl20WithIpopt(const Hl20Setup& setup, const IpoptSettings& settings,
                                const Hl20Start& start, IpoptOutcome* outcome) {
  return SolveStagedWithIpopt(MakeStagedProblem(setup), WarmLayout(setup, start),
                              start.warm_start_name, settings, outcome);
}

}  // namespace ttc::hl20
