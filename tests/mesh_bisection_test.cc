// Bisection of chosen segments keeps every group's grid nested, adds only what nesting
// needs, and leaves the other groups alone.
#include "src/transcription/mesh_bisection.h"

#include <gtest/gtest.h>

#include <random>

namespace ttc {
namespace {

std::vector<bool> Only(int segments, std::vector<int> marked) {
  std::vector<bool> flags(segments, false);
  for (int i : marked) flags[i] = true;
  return flags;
}

double Tau(const SegmentEdges& e, int k) { return double(e.edges[k]) / e.units; }

TEST(MeshBisection, SplittingAFastSegmentLeavesTheSlowGroupAlone) {
  const std::vector<SegmentEdges> mesh = {UniformEdges(12), UniformEdges(48)};
  const auto out = BisectSegments(mesh, {Only(12, {}), Only(48, {5})});
  EXPECT_EQ(out[0], UniformEdges(12));
  ASSERT_EQ(out[1].segments(), 49);
  EXPECT_DOUBLE_EQ(Tau(out[1], 6), 5.5 / 48);
  EXPECT_EQ(ValidateNesting(out), "");
}

TEST(MeshBisection, SplittingASlowSegmentSplitsTheFineOnesOnlyWhereNestingNeedsIt) {
  // Ratio 4: the new slow centres (1/8, 3/8 of [0, 1/2]) are fast edges already.
  auto out = BisectSegments({UniformEdges(2), UniformEdges(8)}, {Only(2, {0}), Only(8, {})});
  EXPECT_EQ(out[0].segments(), 3);
  EXPECT_EQ(out[1], UniformEdges(8));
  // The standard scheme stays one grid: the fine group follows the split exactly.
  out = BisectSegments({UniformEdges(2), UniformEdges(2)}, {Only(2, {0}), Only(2, {})});
  EXPECT_EQ(out[0].segments(), 3);
  EXPECT_EQ(out[1], out[0]);
  // Ratio 1 with a centre split off: a slow centre inside a fine segment, off its centre.
  out = BisectSegments({UniformEdges(1), UniformEdges(2)}, {Only(1, {0}), Only(2, {})});
  EXPECT_EQ(out[0].segments(), 2);
  EXPECT_EQ(out[1], UniformEdges(2));  // 1/4 and 3/4 are the fine centres
  EXPECT_EQ(ValidateNesting(out), "");
}

TEST(MeshBisection, RandomRefinementsStayNested) {
  std::mt19937 random(7);
  std::bernoulli_distribution pick(0.2);
  std::vector<SegmentEdges> mesh = {UniformEdges(2), UniformEdges(4), UniformEdges(12)};
  for (int pass = 0; pass < 6; ++pass) {
    std::vector<std::vector<bool>> split;
    int marked = 0;
    for (const SegmentEdges& e : mesh) {
      split.emplace_back();
      for (int i = 0; i < e.segments(); ++i) {
        split.back().push_back(pick(random));
        marked += split.back().back();
      }
    }
    const auto out = BisectSegments(mesh, split);
    ASSERT_EQ(ValidateNesting(out), "") << "pass " << pass;
    for (size_t g = 0; g < mesh.size(); ++g) {
      int wanted = 0;
      for (bool b : split[g]) wanted += b;
      EXPECT_GE(out[g].segments(), mesh[g].segments() + wanted);
      // Every old edge is still an edge.
      for (int k = 0; k <= mesh[g].segments(); ++k) {
        const double tau = Tau(mesh[g], k);
        bool found = false;
        for (int j = 0; j <= out[g].segments(); ++j) found |= Tau(out[g], j) == tau;
        EXPECT_TRUE(found) << "group " << g << " edge " << tau;
      }
    }
    mesh = out;
  }
}

TEST(MeshBisection, RefusesMismatchedFlags) {
  EXPECT_THROW(BisectSegments({UniformEdges(2)}, {Only(3, {})}), std::invalid_argument);
  EXPECT_THROW(BisectSegments({UniformEdges(2), UniformEdges(3)}, {Only(2, {}), Only(3, {})}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttc
