#include "src/transcription/grid.h"

#include <gtest/gtest.h>

#include "src/transcription/collocation_weights.h"

namespace ttc {
namespace {

TEST(Grid, CountsAndOrder) {
  const GroupGrid g = MakeGroupGrid("rotational", 48);
  EXPECT_EQ(g.node_tau.size(), 97u);
  EXPECT_EQ(g.collocation_tau.size(), 96u);
  EXPECT_EQ(g.control_tau.size(), 193u);
  for (size_t i = 1; i < g.node_tau.size(); ++i)
    EXPECT_LT(g.node_tau[i - 1], g.node_tau[i]);
  for (size_t i = 1; i < g.control_tau.size(); ++i) {
    EXPECT_LT(g.control_tau[i - 1], g.control_tau[i]);
  }
  EXPECT_EQ(g.node_tau.front(), 0.0);
  EXPECT_EQ(g.node_tau.back(), 1.0);
}

TEST(Grid, CoarseNodesAreFineNodes) {
  const GroupGrid coarse = MakeGroupGrid("translational", 12);
  const GroupGrid fine = MakeGroupGrid("rotational", 48);
  for (int k = 0; k < coarse.num_nodes(); ++k) {
    EXPECT_NEAR(fine.node_tau[FineNodeOfCoarseNode(coarse, fine, k)], coarse.node_tau[k],
                1e-15);
  }
}

TEST(Grid, SegmentOf) {
  const GroupGrid g = MakeGroupGrid("g", 4);
  double s = -1;
  EXPECT_EQ(g.SegmentOf(0.0, &s), 0);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(g.SegmentOf(0.3, &s), 1);
  EXPECT_NEAR(s, 0.2, 1e-15);
  EXPECT_EQ(g.SegmentOf(1.0, &s), 3);
  EXPECT_NEAR(s, 1.0, 1e-15);
}

TEST(Grid, Nesting) {
  EXPECT_EQ(ValidateNesting({12, 48}), "");
  EXPECT_EQ(ValidateNesting({48, 48}), "");
  EXPECT_EQ(ValidateNesting({6, 12, 48}), "");
  EXPECT_NE(ValidateNesting({12, 30}), "");
  EXPECT_NE(ValidateNesting({0, 48}), "");
  EXPECT_NE(ValidateNesting({}), "");
  EXPECT_THROW(MakeGroupGrid("g", 0), std::invalid_argument);
}

}  // namespace
}  // namespace ttc
