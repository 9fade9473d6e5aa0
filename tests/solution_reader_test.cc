// The strict solution-file reader: a file written by SolutionJson reads back to the same
// values, and every kind of damage is refused with the field's path.
#include "src/io/solution_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/check/multipliers.h"
#include "src/io/solution_file.h"
#include "src/transcription/transcription.h"

namespace ttc {
namespace {

using nlohmann::json;

class SolutionReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    layout_ = MakeLayout(problem_.spec(), scheme_);
    hl20::FillGuess(hl20::Hl20Guess{}, layout_.get());
    ApplyBoundaryConditions(problem_.spec(), layout_.get());
    SolutionStatus status;
    status.message = "test";
    document_ = SolutionJson(problem_.spec(), scheme_, *layout_, false,
                             "touchdown_velocity", status, {});
  }

  // The error's path when `mutate` damages the document, or "" if it still reads.
  std::string ErrorPath(const std::function<void(json&)>& mutate) const {
    json j = document_;
    mutate(j);
    try {
      ParseSolution(j);
    } catch (const SolutionFileError& e) {
      return e.path();
    }
    return "";
  }

  const hl20::Hl20Problem problem_;
  const Scheme scheme_ = TwoTimescaleScheme(2, 2, 3);
  std::unique_ptr<VariableLayout> layout_;
  json document_;
};

TEST_F(SolutionReaderTest, ReadsBackEveryValueExactly) {
  const SolutionData data = ParseSolution(document_);
  EXPECT_EQ(data.scheme().segments, scheme_.segments);
  EXPECT_EQ(data.scheme_name, "two-timescale");
  EXPECT_EQ(data.final_time, *layout_->final_time());
  auto copy = MakeLayout(problem_.spec(), data.scheme());
  LoadIntoLayout(data, problem_.spec(), copy.get());
  for (int k = 0; k < layout_->num_parameters(); ++k) {
    EXPECT_EQ(copy->state(0, 0)[k], layout_->state(0, 0)[k]) << k;
  }
  // Through text too: the writer's digits must read back to the same doubles.
  const SolutionData reread = ParseSolution(json::parse(document_.dump(1)));
  EXPECT_EQ(reread.groups[1].x[3][2], layout_->state(1, 3)[2]);
  EXPECT_EQ(reread.control_u[5][4], layout_->control(5)[4]);
}

// A refined mesh's file: the segments come back from the node times alone, every value
// bit for bit, and a layout of other segments is refused.
TEST_F(SolutionReaderTest, MultiplierAndOptimalitySectionsRoundTrip) {
  const auto map = MakeCrossGridMap(*layout_);
  const MultiplierOptions options;
  const MultiplierEstimate m =
      EstimateMultipliersAt(problem_, *map, layout_.get(), options);
  json j = document_;
  j["multipliers"] =
      MultipliersSectionJson(m, CostatesFromMultipliers(m, problem_.spec(), *layout_));
  j["optimality"] = OptimalitySectionJson(m, options);
  const SolutionData data = ParseSolution(json::parse(j.dump()));
  ASSERT_TRUE(data.has_optimality);
  EXPECT_EQ(data.stationarity, m.stationarity);
  EXPECT_EQ(data.complementarity, m.complementarity);
  int defect_blocks = 0;
  for (const BlockMultipliers& b : m.blocks) {
    if (b.kind != "defect") continue;
    ++defect_blocks;
    const json& read = data.multipliers["defects"][b.group][b.index];
    ASSERT_EQ(read.size(), b.lambda.size());
    for (size_t k = 0; k < b.lambda.size(); ++k)
      EXPECT_EQ(read[k].get<double>(), b.lambda[k]);
  }
  EXPECT_EQ(defect_blocks, 2 + 6);
  // Damage names the field.
  auto error = [&j](const std::function<void(json&)>& mutate) {
    json damaged = j;
    mutate(damaged);
    try {
      ParseSolution(damaged);
    } catch (const SolutionFileError& e) {
      return e.path();
    }
    return std::string();
  };
  EXPECT_EQ(error([](json& d) { d["optimality"].erase("stationarity"); }),
            "optimality.stationarity");
  EXPECT_EQ(error([](json& d) { d["optimality"]["complementarity"] = -1; }),
            "optimality.complementarity");
  EXPECT_EQ(error([](json& d) { d["multipliers"]["defects"]["rotational"].erase(0); }),
            "multipliers.defects.rotational");
  EXPECT_EQ(
      error([](json& d) { d["multipliers"]["defects"]["translational"][1][2] = "x"; }),
      "multipliers.defects.translational[1][2]");
}

TEST(SolutionReader, UnequalSegmentsRoundTrip) {
  const hl20::Hl20Problem problem;
  const Scheme unequal{"two-timescale",
                       {3, 8},
                       {SegmentEdges{32, {0, 8, 16, 32}},
                        SegmentEdges{32, {0, 2, 4, 8, 12, 16, 20, 24, 32}}}};
  auto layout = MakeLayout(problem.spec(), unequal);
  hl20::FillGuess(hl20::Hl20Guess{}, layout.get());
  ApplyBoundaryConditions(problem.spec(), layout.get());
  const json document = SolutionJson(problem.spec(), unequal, *layout, false,
                                     "touchdown_velocity", SolutionStatus{}, {});
  const SolutionData data = ParseSolution(json::parse(document.dump()));
  const Scheme read = data.scheme();
  ASSERT_TRUE(read.refined());
  EXPECT_EQ(read.segments, unequal.segments);
  EXPECT_EQ(read.edges, unequal.edges);
  auto copy = MakeLayout(problem.spec(), read);
  LoadIntoLayout(data, problem.spec(), copy.get());
  for (int k = 0; k < layout->num_parameters(); ++k) {
    EXPECT_EQ(copy->state(0, 0)[k], layout->state(0, 0)[k]) << k;
  }
  // Same counts, other edges: refused, naming the times.
  const Scheme other{"two-timescale",
                     {3, 8},
                     {SegmentEdges{32, {0, 8, 16, 32}},
                      SegmentEdges{32, {0, 4, 8, 12, 16, 20, 24, 28, 32}}}};
  auto wrong = MakeLayout(problem.spec(), other);
  try {
    LoadIntoLayout(data, problem.spec(), wrong.get());
    ADD_FAILURE() << "loaded into other segments";
  } catch (const SolutionFileError& e) {
    EXPECT_EQ(e.path(), "nodes.rotational.t");
  }
}

TEST_F(SolutionReaderTest, NamesTheFieldOfEveryKindOfDamage) {
  EXPECT_EQ(ErrorPath([](json&) {}), "");
  EXPECT_EQ(ErrorPath([](json& j) { j["extra"] = 1; }), "extra");
  EXPECT_EQ(ErrorPath([](json& j) { j["status"]["surprise"] = true; }),
            "status.surprise");
  EXPECT_EQ(ErrorPath([](json& j) { j.erase("final_time"); }), "final_time");
  EXPECT_EQ(ErrorPath([](json& j) { j["final_time"] = "long"; }), "final_time");
  EXPECT_EQ(ErrorPath([](json& j) { j["status"]["feasible"] = 1; }), "status.feasible");
  // NaN and Inf: the JSON writer turns them into null.
  EXPECT_EQ(ErrorPath([](json& j) {
              j["nodes"]["rotational"]["x"][3][2] =
                  std::numeric_limits<double>::quiet_NaN();
            }),
            "nodes.rotational.x[3][2]");
  EXPECT_EQ(ErrorPath([](json& j) {
              j["control_points"]["u"][1][0] = std::numeric_limits<double>::infinity();
            }),
            "control_points.u[1][0]");
  EXPECT_EQ(ErrorPath([](json& j) { j["nodes"]["rotational"]["x"][3].erase(2); }),
            "nodes.rotational.x[3]");
  EXPECT_EQ(ErrorPath([](json& j) { j["nodes"]["translational"]["x"].erase(1); }),
            "nodes.translational.x");
  EXPECT_EQ(ErrorPath([](json& j) {
              j["nodes"]["rotational"]["t"][3] = j["nodes"]["rotational"]["t"][2];
            }),
            "nodes.rotational.t[3]");
  EXPECT_EQ(ErrorPath([](json& j) {
              j["nodes"]["rotational"]["t"][2] =
                  j["nodes"]["rotational"]["t"][2].get<double>() + 0.01;
            }),
            "nodes.rotational.t[2]");
  // Segments that do not match the arrays, or do not nest.
  EXPECT_EQ(ErrorPath([](json& j) { j["scheme"]["groups"][1]["segments"] = 4; }),
            "nodes.rotational.t");
  // 5 could nest with 2 on unequal segments: the times say it does not match.
  EXPECT_EQ(ErrorPath([](json& j) { j["scheme"]["groups"][1]["segments"] = 5; }),
            "nodes.rotational.t");
  EXPECT_EQ(ErrorPath([](json& j) { j["scheme"]["groups"][1]["segments"] = 1; }),
            "scheme.groups");
  EXPECT_EQ(ErrorPath([](json& j) { j["scheme"]["groups"][0]["segments"] = 0; }),
            "scheme.groups[0].segments");
  EXPECT_EQ(ErrorPath([](json& j) { j["nodes"].erase("rotational"); }),
            "nodes.rotational");
  EXPECT_EQ(ErrorPath([](json& j) { j["format"] = "something-else/2"; }), "format");
}

TEST_F(SolutionReaderTest, RefusesAFileForAnotherProblem) {
  json j = document_;
  j["scheme"]["groups"][0]["states"][1] = "latitude";
  const SolutionData data = ParseSolution(j);
  auto layout = MakeLayout(problem_.spec(), data.scheme());
  try {
    LoadIntoLayout(data, problem_.spec(), layout.get());
    FAIL() << "loaded a file with another state name";
  } catch (const SolutionFileError& e) {
    EXPECT_EQ(e.path(), "scheme.groups[0].states[1]");
  }
}

TEST(SolutionReader, UnreadableAndNonJsonFilesAreErrors) {
  EXPECT_THROW(ReadSolutionFile("/nonexistent/solution.json"), SolutionFileError);
  const std::string file = testing::TempDir() + "/not_json.json";
  std::ofstream(file) << "{ \"format\": NaN }";
  EXPECT_THROW(ReadSolutionFile(file), SolutionFileError);
}

}  // namespace
}  // namespace ttc
