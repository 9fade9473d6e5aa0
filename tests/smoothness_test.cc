// Total variation of sequences and of a layout's states and controls.
#include "src/check/smoothness.h"

#include <gtest/gtest.h>

#include <cmath>

#include "src/transcription/scheme.h"

namespace ttc {
namespace {

TEST(Smoothness, TotalVariationOfMonotoneAndAlternatingSequences) {
  EXPECT_EQ(TotalVariation({}), 0.0);
  EXPECT_EQ(TotalVariation({3.0}), 0.0);
  EXPECT_DOUBLE_EQ(TotalVariation({0.0, 1.0, 1.5, 4.0}), 4.0);  // monotone: net change
  // Alternating at amplitude 1 around 0: 2 per step.
  EXPECT_DOUBLE_EQ(TotalVariation({1.0, -1.0, 1.0, -1.0, 1.0}), 8.0);
}

TEST(Smoothness, EveryStateOverItsNodesAndEveryControlOverItsPoints) {
  ProblemSpec spec;
  spec.groups = {{"slow", {{"a", {}, 2.0}}}, {"fast", {{"b", {}, 1.0}, {"c", {}, 1.0}}}};
  spec.controls = {{"u", {}, 0.5}};
  auto layout = MakeLayout(spec, TwoTimescaleScheme(2, 2, 2));
  for (int n = 0; n < layout->grid(0).num_nodes(); ++n) layout->state(0, n)[0] = n;
  for (int n = 0; n < layout->grid(1).num_nodes(); ++n) {
    layout->state(1, n)[0] = n % 2 == 0 ? 1.0 : -1.0;
    layout->state(1, n)[1] = 7.0;
  }
  for (int p = 0; p < layout->num_control_points(); ++p) layout->control(p)[0] = -p;
  const std::vector<QuantityVariation> v = TotalVariations(spec, *layout);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].group, "slow");
  EXPECT_EQ(v[0].name, "a");
  EXPECT_EQ(v[0].points, 5);  // 2 segments: 5 nodes
  EXPECT_DOUBLE_EQ(v[0].total, 4.0);
  EXPECT_DOUBLE_EQ(v[0].scaled, 2.0);
  EXPECT_DOUBLE_EQ(v[0].net, 4.0);
  EXPECT_EQ(v[1].points, 9);  // 4 fast segments
  EXPECT_DOUBLE_EQ(v[1].total, 16.0);
  EXPECT_DOUBLE_EQ(v[1].net, 0.0);
  EXPECT_DOUBLE_EQ(v[2].total, 0.0);
  EXPECT_EQ(v[3].group, "controls");
  EXPECT_EQ(v[3].points, 9);  // 4 per coarse segment + 1
  EXPECT_DOUBLE_EQ(v[3].total, 8.0);
  EXPECT_DOUBLE_EQ(v[3].scaled, 16.0);
  const nlohmann::json j = ToJson(v);
  EXPECT_EQ(j[1]["name"], "b");
  EXPECT_DOUBLE_EQ(j[1]["total_variation"].get<double>(), 16.0);
  EXPECT_NE(Describe(v).find("controls"), std::string::npos);
}

}  // namespace
}  // namespace ttc
