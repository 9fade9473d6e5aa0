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
  EXPECT_NE(ValidateNesting(std::vector<int>{}), "");
  EXPECT_THROW(MakeGroupGrid("g", 0), std::invalid_argument);
}

// Three segments of widths 1/4, 1/4, 1/2: units 8, edges 0 2 4 8.
SegmentEdges Unequal() { return {8, {0, 2, 4, 8}}; }

TEST(Grid, UnequalSegmentsHaveTheirOwnWidths) {
  const GroupGrid g = MakeGroupGrid("g", Unequal());
  EXPECT_FALSE(g.uniform);
  ASSERT_EQ(g.segments, 3);
  EXPECT_EQ(g.node_tau, (std::vector<double>{0, 0.125, 0.25, 0.375, 0.5, 0.75, 1}));
  EXPECT_DOUBLE_EQ(g.Width(2), 0.5);
  EXPECT_DOUBLE_EQ(g.WidthInverse(0), 4.0);
  EXPECT_NEAR(g.collocation_tau[4], 0.5 + kCollocationA * 0.5, 1e-15);
  EXPECT_EQ(g.control_tau[8], 0.5);
  EXPECT_EQ(g.control_tau[10], 0.75);  // the last segment's centre
  double s = -1;
  EXPECT_EQ(g.SegmentOf(0.3, &s), 1);
  EXPECT_NEAR(s, 0.2, 1e-15);
  EXPECT_EQ(g.SegmentOf(0.875, &s), 2);
  EXPECT_NEAR(s, 0.75, 1e-15);
  EXPECT_EQ(g.SegmentOf(1.0, &s), 2);
  EXPECT_NEAR(s, 1.0, 1e-15);
}

TEST(Grid, UniformEdgesGiveThePaperGridBitForBit) {
  const GroupGrid by_count = MakeGroupGrid("g", 12);
  const GroupGrid by_edges = MakeGroupGrid("g", UniformEdges(12).Scaled(3));
  EXPECT_TRUE(by_edges.uniform);
  EXPECT_EQ(by_edges.node_tau, by_count.node_tau);
  EXPECT_EQ(by_edges.collocation_tau, by_count.collocation_tau);
  EXPECT_EQ(by_edges.control_tau, by_count.control_tau);
  EXPECT_EQ(by_edges.WidthInverse(5), 12.0);
}

TEST(Grid, BadEdgesAreRefused) {
  EXPECT_THROW(MakeGroupGrid("g", SegmentEdges{8, {0, 3, 8}}), std::invalid_argument);
  EXPECT_THROW(MakeGroupGrid("g", SegmentEdges{8, {0, 4, 4, 8}}), std::invalid_argument);
  EXPECT_THROW(MakeGroupGrid("g", SegmentEdges{8, {0, 4, 6}}), std::invalid_argument);
  EXPECT_THROW(MakeGroupGrid("g", SegmentEdges{8, {0}}), std::invalid_argument);
}

TEST(Grid, UnequalNesting) {
  // Coarse [0, 1/2], [1/2, 1]; fine splits the first coarse segment in four, the second
  // in two: every coarse edge a fine edge, every coarse centre a fine node.
  const SegmentEdges coarse{4, {0, 2, 4}};
  const SegmentEdges fine{16, {0, 2, 4, 6, 8, 12, 16}};
  EXPECT_EQ(ValidateNesting({coarse, fine}), "");
  EXPECT_EQ(ValidateNesting({coarse, coarse}), "");  // standard scheme
  // A coarse centre (t/T = 3/4) that is not a fine node.
  EXPECT_NE(ValidateNesting({coarse, SegmentEdges{16, {0, 2, 4, 6, 8, 10, 16}}}), "");
  // A coarse edge (1/2) that is only a fine centre: the fine quintic would straddle it.
  EXPECT_NE(ValidateNesting({coarse, SegmentEdges{8, {0, 2, 6, 8}}}), "");
  const GroupGrid c = MakeGroupGrid("c", coarse), f = MakeGroupGrid("f", fine);
  EXPECT_EQ(FineNodeOfCoarseNode(c, f, 1), 4);   // t/T = 1/4
  EXPECT_EQ(FineNodeOfCoarseNode(c, f, 3), 10);  // t/T = 3/4
}

TEST(Grid, EdgesFromNodeTimesRoundTrip) {
  std::string why;
  const GroupGrid uniform = MakeGroupGrid("g", 7);
  EXPECT_EQ(EdgesFromNodeTau(uniform.node_tau, 1e-12, &why), UniformEdges(7));
  const SegmentEdges fine{16, {0, 2, 4, 6, 8, 12, 16}};
  std::vector<double> tau = MakeGroupGrid("f", fine).node_tau;
  const SegmentEdges read = EdgesFromNodeTau(tau, 1e-12, &why);
  EXPECT_EQ(read, fine);
  EXPECT_FALSE(read.uniform());
  tau[3] += 1e-3;  // a centre off its segment's middle
  EXPECT_TRUE(EdgesFromNodeTau(tau, 1e-12, &why).edges.empty());
  EXPECT_NE(why, "");
}

}  // namespace
}  // namespace ttc
