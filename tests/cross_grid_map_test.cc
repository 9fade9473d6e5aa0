// Cross-grid interpolation reproduces quintic states and quartic controls exactly.
#include "src/transcription/cross_grid_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "src/transcription/scheme.h"
#include "src/transcription/trajectory_evaluator.h"
#include "src/transcription/transcription.h"
#include "tests/polynomial_problem.h"

namespace ttc {
namespace {

using testing_problems::FillExact;
using testing_problems::PolynomialProblem;
using testing_problems::Quartic;

TEST(CrossGridMap, QuinticStatesAndQuarticControlsAreExact) {
  const PolynomialProblem problem;
  // A refined mesh: unequal, nested segments in both groups.
  const Scheme unequal{
      "multi-rate",
      {3, 7},
      {SegmentEdges{16, {0, 4, 8, 16}}, SegmentEdges{16, {0, 2, 4, 6, 8, 10, 12, 16}}}};
  for (const Scheme& scheme : {TwoTimescaleScheme(2, 3, 4), TwoTimescaleScheme(2, 2, 3),
                               StandardScheme(2, 5), unequal}) {
    auto layout = MakeLayout(problem.spec(), scheme);
    auto map = MakeCrossGridMap(*layout);
    const double T = 1.7;
    FillExact(problem, T, layout.get());
    TrajectoryEvaluator<double, PolynomialProblem> ev(
        problem, *map, [&](const BlockRef& b) -> const double* {
          return internal::BlockValues(layout.get(), b);
        });
    double worst_state = 0, worst_control = 0;
    for (int m = 0; m < map->num_lattice_points(); ++m) {
      const double t = map->LatticeTau(m) * T;
      for (int k = 0; k < 3; ++k)
        worst_state =
            std::max(worst_state, std::abs(ev.StateAtLattice(m)[k] - problem.P(t, k)));
      worst_control =
          std::max(worst_control, std::abs(ev.ControlAtLattice(m)[0] - Quartic(t)));
    }
    for (int g = 0; g < 2; ++g) {
      for (int p = 0; p < 2 * layout->grid(g).segments; ++p) {
        const double t = map->CollocationTau(g, p) * T;
        for (int k = 0; k < 3; ++k) {
          worst_state = std::max(
              worst_state, std::abs(ev.StateAtCollocation(g, p)[k] - problem.P(t, k)));
        }
        worst_control = std::max(worst_control,
                                 std::abs(ev.ControlAtCollocation(g, p)[0] - Quartic(t)));
      }
    }
    EXPECT_LT(worst_state, 1e-12) << scheme.Describe();
    EXPECT_LT(worst_control, 1e-12) << scheme.Describe();
  }
}

TEST(CrossGridMap, CoarseNodesAreLatticePoints) {
  const CrossGridMap map({MakeGroupGrid("slow", 12), MakeGroupGrid("fast", 48)});
  EXPECT_EQ(map.num_lattice_points(), 97);
  for (int j = 0; j < 25; ++j) {
    EXPECT_EQ(map.LatticeOfNode(0, j), 4 * j);  // uniform: node j * n_fine / n_coarse
    EXPECT_EQ(map.NodeOf(0, 4 * j), j);
    EXPECT_TRUE(map.IsNodeOf(0, map.LatticeOfNode(0, j)));
    EXPECT_NEAR(map.LatticeTau(map.LatticeOfNode(0, j)), map.grid(0).node_tau[j], 1e-15);
  }
  EXPECT_FALSE(map.IsNodeOf(0, 2));
}

TEST(CrossGridMap, RejectsNonNestedGrids) {
  EXPECT_THROW(CrossGridMap({MakeGroupGrid("slow", 12), MakeGroupGrid("fast", 30)}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttc
