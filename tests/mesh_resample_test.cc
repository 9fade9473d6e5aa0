// Mesh continuation's resampling: quintic states (with their rates) and quartic controls
// arrive exactly on any other mesh (finer or coarser, other ratio, standard); T is
// carried; a state off the quintic is not reproduced; other problems' layouts refused.
#include "src/transcription/mesh_resample.h"

#include <gtest/gtest.h>

#include <cmath>

#include "src/transcription/scheme.h"
#include "tests/polynomial_problem.h"

namespace ttc {
namespace {

using testing_problems::FillExact;
using testing_problems::PolynomialProblem;

double WorstDifference(const VariableLayout& a, const VariableLayout& b) {
  double worst = 0;
  for (int i = 0; i < a.num_parameters(); ++i)
    worst = std::max(worst, std::abs(a.state(0, 0)[i] - b.state(0, 0)[i]));
  return worst;
}

TEST(MeshResample, QuinticStatesAndQuarticControlsArriveExactlyOnAnyMesh) {
  const PolynomialProblem problem;
  const double T = 1.3;
  auto from = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  auto from_map = MakeCrossGridMap(*from);
  FillExact(problem, T, from.get());
  const Scheme unequal{
      "multi-rate",
      {3, 7},
      {SegmentEdges{16, {0, 4, 8, 16}}, SegmentEdges{16, {0, 2, 4, 6, 8, 10, 12, 16}}}};
  for (const Scheme& scheme :
       {TwoTimescaleScheme(2, 6, 4), TwoTimescaleScheme(2, 5, 2),
        TwoTimescaleScheme(2, 2, 4), StandardScheme(2, 7), unequal}) {
    auto to = MakeLayout(problem.spec(), scheme);
    ResampleLayout(problem, *from, *from_map, to.get());
    auto expected = MakeLayout(problem.spec(), scheme);
    FillExact(problem, T, expected.get());
    ASSERT_EQ(to->num_parameters(), expected->num_parameters());
    EXPECT_LT(WorstDifference(*to, *expected), 1e-12) << scheme.Describe();
    EXPECT_EQ(*to->final_time(), T);
  }
}

TEST(MeshResample, FromUnequalSegmentsBackToEqualOnes) {
  const PolynomialProblem problem;
  const double T = 0.9;
  const Scheme unequal{
      "multi-rate",
      {3, 7},
      {SegmentEdges{16, {0, 4, 8, 16}}, SegmentEdges{16, {0, 2, 4, 6, 8, 10, 12, 16}}}};
  auto from = MakeLayout(problem.spec(), unequal);
  auto from_map = MakeCrossGridMap(*from);
  FillExact(problem, T, from.get());
  auto to = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 4, 3));
  ResampleLayout(problem, *from, *from_map, to.get());
  auto expected = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 4, 3));
  FillExact(problem, T, expected.get());
  EXPECT_LT(WorstDifference(*to, *expected), 1e-12);
}

TEST(MeshResample, NodesOffTheQuinticAreNotReproducedSoTheTestCanFail) {
  const PolynomialProblem problem;
  const double T = 1.3;
  auto from = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  auto from_map = MakeCrossGridMap(*from);
  FillExact(problem, T, from.get());
  from->state(0, 1)[0] += 0.01;  // a segment centre off the quintic
  auto to = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 6, 4));
  ResampleLayout(problem, *from, *from_map, to.get());
  auto expected = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 6, 4));
  FillExact(problem, T, expected.get());
  EXPECT_GT(WorstDifference(*to, *expected), 1e-3);
}

TEST(MeshResample, RefusesAnotherProblemsLayout) {
  const PolynomialProblem problem;
  auto from = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  auto from_map = MakeCrossGridMap(*from);
  VariableLayout other({{"slow", {"a"}, 3}, {"fast", {"c"}, 12}}, {"u"});
  EXPECT_THROW(ResampleLayout(problem, *from, *from_map, &other), std::invalid_argument);
}

}  // namespace
}  // namespace ttc
