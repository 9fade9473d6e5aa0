#include "src/io/solution_file.h"

#include <gtest/gtest.h>

namespace ttc {
namespace {

MeshPass Pass(std::vector<int> segments, double objective, const std::string& model) {
  MeshPass p;
  p.scheme.segments = std::move(segments);
  p.objective = objective;
  p.feasible = true;
  p.easier_model = model;
  return p;
}

// The first pass of --first-mesh-on-easier-model is solved on a smoothed model: its
// record names that model, so its objective is not read as the problem's. The passes
// on the problem's own model carry no such field.
TEST(MeshSectionJson, APassOnAnEasierModelNamesItAndTheOthersDoNot) {
  MeshOutcome mesh;
  mesh.tolerance = 1e-4;
  mesh.history = {Pass({12, 48}, 98.19, "e=1"), Pass({21, 96}, 97.9, "")};
  const nlohmann::json j = MeshSectionJson(mesh);
  ASSERT_EQ(j["passes"].size(), 2u);
  EXPECT_EQ(j["passes"][0]["segments"], nlohmann::json({12, 48}));
  ASSERT_TRUE(j["passes"][0].contains("easier_model"));
  EXPECT_EQ(j["passes"][0]["easier_model"], "e=1");
  EXPECT_EQ(j["passes"][0]["objective"].get<double>(), 98.19);
  EXPECT_FALSE(j["passes"][1].contains("easier_model"));
  EXPECT_EQ(j["passes"][1]["segments"], nlohmann::json({21, 96}));
}

}  // namespace
}  // namespace ttc
