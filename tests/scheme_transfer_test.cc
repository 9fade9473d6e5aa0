// A multi-rate point carried onto the standard scheme of its fine grid keeps its
// trajectory: exact for quintic states and quartic controls.
#include "src/transcription/scheme_transfer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "src/transcription/scheme.h"
#include "tests/polynomial_problem.h"

namespace ttc {
namespace {

using testing_problems::FillExact;
using testing_problems::PolynomialProblem;

TEST(SchemeTransfer, QuinticStatesAndQuarticControlsArriveExactly) {
  const PolynomialProblem problem;
  const double T = 1.3;
  auto from = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  auto from_map = MakeCrossGridMap(*from);
  FillExact(problem, T, from.get());
  auto to = MakeLayout(problem.spec(), StandardScheme(2, 12));
  TransferToFinestGrid(problem, *from, *from_map, to.get());

  auto expected = MakeLayout(problem.spec(), StandardScheme(2, 12));
  FillExact(problem, T, expected.get());
  ASSERT_EQ(to->num_parameters(), expected->num_parameters());
  double worst = 0;
  for (int i = 0; i < to->num_parameters(); ++i) {
    worst = std::max(worst, std::abs(to->state(0, 0)[i] - expected->state(0, 0)[i]));
  }
  EXPECT_LT(worst, 1e-12);
  // The fine group is copied, not interpolated.
  for (int n = 0; n < to->grid(1).num_nodes(); ++n) {
    EXPECT_EQ(to->state(1, n)[0], from->state(1, n)[0]);
  }
}

TEST(SchemeTransfer, RejectsATargetOffTheFineGrid) {
  const PolynomialProblem problem;
  auto from = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  auto from_map = MakeCrossGridMap(*from);
  auto to = MakeLayout(problem.spec(), StandardScheme(2, 6));
  EXPECT_THROW(TransferToFinestGrid(problem, *from, *from_map, to.get()),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttc
