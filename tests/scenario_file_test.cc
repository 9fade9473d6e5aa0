// src/batch/scenario_file.cc: reading, dotted paths, draws, distances.
#include "src/batch/scenario_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

namespace ttc {
namespace {

using nlohmann::json;

const std::string kBase = std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json";

std::string WriteScenarioFile(const std::string& name, const json& j) {
  const std::string path = std::string(TTC_TEST_OUTPUT_DIR) + "/" + name + "." +
                           std::to_string(getpid()) + ".json";
  std::ofstream(path) << j.dump(1);
  return path;
}

json Dispersed(int count, uint64_t seed) {
  return {{"format", "ttc-scenarios/1"},
          {"base", kBase},
          {"dispersions",
           {{"count", count},
            {"seed", seed},
            {"fields",
             {{"vehicle.mass_kg", {{"normal", {8664.0, 200.0}}}},
              {"initial_conditions.psi_deg", {{"uniform", {0.0, 5.0}}}}}}}}};
}

TEST(SetDottedPath, ReplacesAnExistingValueOnly) {
  json doc = {{"vehicle", {{"mass_kg", 1.0}}}};
  SetDottedPath(doc, "vehicle.mass_kg", 2.5);
  EXPECT_EQ(doc["vehicle"]["mass_kg"].get<double>(), 2.5);
  try {
    SetDottedPath(doc, "vehicle.mass", 1.0);
    FAIL() << "a path not in the document was set";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle.mass"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SetDottedPath(doc, "vehicle.mass_kg.x", 1.0), std::invalid_argument);
  EXPECT_THROW(SetDottedPath(doc, "", 1.0), std::invalid_argument);
}

TEST(PortableRandom, UniformAndNormalHaveTheirMoments) {
  PortableRandom r(5);
  double sum = 0, sum2 = 0, usum = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x;
    sum2 += x * x;
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    usum += u;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
  EXPECT_NEAR(usum / n, 0.5, 0.005);
}

TEST(ReadScenarioFile, DrawsAreReproducibleFromTheSeed) {
  const ScenarioSet a = ReadScenarioFile(WriteScenarioFile("draws_a", Dispersed(5, 17)));
  const ScenarioSet b = ReadScenarioFile(WriteScenarioFile("draws_b", Dispersed(5, 17)));
  const ScenarioSet c = ReadScenarioFile(WriteScenarioFile("draws_c", Dispersed(5, 18)));
  ASSERT_EQ(a.scenarios.size(), 5u);
  EXPECT_EQ(a.scenarios[0].id, "d1");
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(a.scenarios[i].set, b.scenarios[i].set);
    EXPECT_NE(a.scenarios[i].set, c.scenarios[i].set);
    const double psi = a.scenarios[i].set.at("initial_conditions.psi_deg").get<double>();
    EXPECT_GE(psi, 0.0);
    EXPECT_LT(psi, 5.0);
  }
  // The distance's scales: the normal's sd, the uniform's sd (width / sqrt 12).
  ASSERT_EQ(a.fields.size(), 2u);
  EXPECT_EQ(a.fields[0].path, "initial_conditions.psi_deg");
  EXPECT_DOUBLE_EQ(a.fields[0].spread, 5.0 / std::sqrt(12.0));
  EXPECT_EQ(a.fields[1].path, "vehicle.mass_kg");
  EXPECT_DOUBLE_EQ(a.fields[1].spread, 200.0);
}

TEST(ReadScenarioFile, ListedScenariosMaterializeAndMeasureDistance) {
  const json j = {{"format", "ttc-scenarios/1"},
                  {"base", kBase},
                  {"solve_options", {"--segments", "2"}},
                  {"scenarios",
                   {{{"id", "a"}, {"set", json::object()}},
                    {{"id", "b"}, {"set", {{"vehicle.mass_kg", 8864.0}}}},
                    {{"id", "c"}, {"set", {{"vehicle.mass_kg", 9064.0}}}}}}};
  const ScenarioSet set = ReadScenarioFile(WriteScenarioFile("listed", j));
  EXPECT_EQ(set.solve_options, (std::vector<std::string>{"--segments", "2"}));
  const json problem = MaterializeScenario(set, set.scenarios[2]);
  EXPECT_EQ(problem["vehicle"]["mass_kg"].get<double>(), 9064.0);
  EXPECT_EQ(problem["vehicle"]["ixx_kg_m2"].get<double>(), 10185.0);
  // Values 8664, 8864, 9064: population sd 163.3; a's mass is the base's.
  ASSERT_EQ(set.fields.size(), 1u);
  EXPECT_NEAR(set.fields[0].spread, 200.0 * std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_NEAR(ScenarioDistance(set, set.scenarios[0], set.scenarios[2]),
              400.0 / set.fields[0].spread, 1e-12);
  EXPECT_LT(ScenarioDistance(set, set.scenarios[1], set.scenarios[2]),
            ScenarioDistance(set, set.scenarios[0], set.scenarios[2]));
}

// Each bad file is refused naming the field.
TEST(ReadScenarioFile, BadInputNamesTheField) {
  const json scenario = {{"id", "a"}, {"set", json::object()}};
  const json good = {
      {"format", "ttc-scenarios/1"}, {"base", kBase}, {"scenarios", {scenario}}};
  struct Case {
    const char* name;
    json file;
    std::string field;
  };
  auto with = [&](const json& patch) { return good.patch(patch); };
  json dispersed = Dispersed(3, 1);
  auto disp = [&](const json& patch) { return dispersed.patch(patch); };
  const std::vector<Case> cases = {
      {"unknown key", with({{{"op", "add"}, {"path", "/extra"}, {"value", 1}}}), "extra"},
      {"wrong format",
       with({{{"op", "replace"}, {"path", "/format"}, {"value", "ttc-scenarios/2"}}}),
       "format"},
      {"no base file",
       with({{{"op", "replace"}, {"path", "/base"}, {"value", "/nope.json"}}}), "base"},
      {"set path not in the problem",
       with({{{"op", "add"}, {"path", "/scenarios/0/set/vehicle.mass"}, {"value", 1.0}}}),
       "scenarios[0].set.vehicle.mass"},
      {"set value of another type",
       with({{{"op", "add"},
              {"path", "/scenarios/0/set/vehicle.mass_kg"},
              {"value", "x"}}}),
       "scenarios[0].set.vehicle.mass_kg"},
      {"duplicate ids",
       with({{{"op", "add"}, {"path", "/scenarios/-"}, {"value", scenario}}}),
       "scenarios[1].id"},
      {"id with a slash",
       with({{{"op", "replace"}, {"path", "/scenarios/0/id"}, {"value", "a/b"}}}),
       "scenarios[0].id"},
      {"unknown scenario key",
       with({{{"op", "add"}, {"path", "/scenarios/0/sets"}, {"value", 1}}}),
       "scenarios[0].sets"},
      {"solve option not a string",
       with({{{"op", "add"}, {"path", "/solve_options"}, {"value", {3}}}}),
       "solve_options[0]"},
      {"solve option the batch sets",
       with({{{"op", "add"}, {"path", "/solve_options"}, {"value", {"--out"}}}}),
       "solve_options[0]"},
      {"no scenarios", with({{{"op", "remove"}, {"path", "/scenarios"}}}), "scenarios"},
      {"count 0",
       disp({{{"op", "replace"}, {"path", "/dispersions/count"}, {"value", 0}}}),
       "dispersions.count"},
      {"sd below 0",
       disp({{{"op", "replace"},
              {"path", "/dispersions/fields/vehicle.mass_kg/normal/1"},
              {"value", -1.0}}}),
       "dispersions.fields.vehicle.mass_kg.normal"},
      {"low above high",
       disp({{{"op", "replace"},
              {"path", "/dispersions/fields/initial_conditions.psi_deg/uniform/0"},
              {"value", 6.0}}}),
       "dispersions.fields.initial_conditions.psi_deg.uniform"},
      {"dispersed path not in the problem",
       disp({{{"op", "add"},
              {"path", "/dispersions/fields/vehicle.nope"},
              {"value", {{"normal", {1.0, 1.0}}}}}}),
       "dispersions.fields.vehicle.nope"},
      {"both distributions",
       disp({{{"op", "add"},
              {"path", "/dispersions/fields/vehicle.mass_kg/uniform"},
              {"value", {1.0, 2.0}}}}),
       "dispersions.fields.vehicle.mass_kg"},
  };
  ASSERT_NO_THROW(ReadScenarioFile(WriteScenarioFile("good", good)));
  ASSERT_NO_THROW(ReadScenarioFile(WriteScenarioFile("good_dispersed", dispersed)));
  for (const Case& c : cases) {
    try {
      ReadScenarioFile(WriteScenarioFile("bad", c.file));
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const JsonFieldError& e) {
      EXPECT_EQ(e.path(), c.field) << c.name << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace ttc
