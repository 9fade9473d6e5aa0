#include "src/solve/feasibility.h"

#include <gtest/gtest.h>

namespace ttc {
namespace {

// Each kind within its tolerance but one: that one is named, even when another kind's
// value is larger in absolute terms (defects are scaled, the others in their own units).
TEST(FeasibilityReport, WorstViolationNamesTheKindFurthestPastItsTolerance) {
  FeasibilityReport r;
  r.defect = {5e-7, "defect/rotational/3:wy@b"};  // half its tolerance 1e-6
  r.path = {2e-7, "path/7:gamma_rate"};
  r.terminal = {3e-6, "terminal/0:h_tf"};  // three times 1e-6: the worst
  r.bound = {0, "bound/translational/0:h[translational node 0]"};
  EXPECT_FALSE(r.feasible(1e-6, 1e-6));
  EXPECT_EQ(r.WorstViolation(1e-6, 1e-6), "terminal 3e-06 at terminal/0:h_tf");
  // With a defect tolerance ten times tighter, the defect is the worst (5x over).
  EXPECT_EQ(r.WorstViolation(1e-7, 1e-6), "defect 5e-07 at defect/rotational/3:wy@b");
}

TEST(FeasibilityReport, WorstViolationOfAFeasiblePointIsItsLargestRatio) {
  FeasibilityReport r;
  r.defect = {1e-8, "defect/translational/0:v@a"};
  r.bound = {5e-7, "bound/rotational/2:p"};
  EXPECT_TRUE(r.feasible(1e-6, 1e-6));
  EXPECT_EQ(r.WorstViolation(1e-6, 1e-6), "bound 5e-07 at bound/rotational/2:p");
}

}  // namespace
}  // namespace ttc
