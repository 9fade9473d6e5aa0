#include "problems/hl20/hl20_solve.h"

#include "src/scheme_transfer.h"

namespace ttc::hl20 {
namespace {

std::unique_ptr<VariableLayout> GuessLayout(const Hl20Setup& setup,
                                            const Scheme& scheme) {
  std::unique_ptr<VariableLayout> layout = MakeLayout(setup.problem.spec(), scheme);
  FillGuess(setup.guess, layout.get());
  ApplyBoundaryConditions(setup.problem.spec(), layout.get());
  return layout;
}

bool IsSingleGrid(const Scheme& scheme) {
  for (int n : scheme.segments) {
    if (n != scheme.segments.front()) return false;
  }
  return true;
}

}  // namespace

Hl20Solution SolveHl20(const Hl20Setup& setup, HomotopySettings settings,
                       const std::function<void(const HomotopyStep&)>& progress) {
  Hl20Solution solution;
  solution.layout = GuessLayout(setup, setup.scheme);
  solution.map = MakeCrossGridMap(*solution.layout);
  settings.bracket = setup.bracket;
  settings.first_step = setup.first_step;

  const int segments = setup.scheme.segments.front();
  constexpr int kSeedRatio = 4;  // the paper's
  if (IsSingleGrid(setup.scheme) && segments % kSeedRatio == 0 && segments > kSeedRatio) {
    const HomotopySettings first_stage_only = [&] {
      HomotopySettings s = settings;
      s.max_steps = 1;
      s.fallback_start = nullptr;
      return s;
    }();
    settings.fallback_start = [&setup, first_stage_only, segments](VariableLayout* to) {
      const Scheme seed_scheme =
          TwoTimescaleScheme(static_cast<int>(setup.scheme.segments.size()),
                             segments / kSeedRatio, kSeedRatio);
      std::unique_ptr<VariableLayout> seed = GuessLayout(setup, seed_scheme);
      std::unique_ptr<CrossGridMap> seed_map = MakeCrossGridMap(*seed);
      const HomotopyResult r =
          RunHomotopy(setup.problem, *seed_map, seed.get(), first_stage_only, nullptr);
      const std::string from = "the " + seed_scheme.Describe() + " first stage";
      if (!r.feasible) return HomotopySettings::Start{from, false, r.solver_iterations};
      TransferToFinestGrid(setup.problem, *seed, *seed_map, to);
      ApplyBoundaryConditions(setup.problem.spec(), to);
      return HomotopySettings::Start{from, true, r.solver_iterations};
    };
  }
  solution.result = RunHomotopy(setup.problem, *solution.map, solution.layout.get(),
                                settings, progress);
  return solution;
}

}  // namespace ttc::hl20
