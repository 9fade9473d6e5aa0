// `ttc batch` run as a separate process: a bad scenario file writes nothing; a batch
// with a broken scenario solves the others; --resume; SIGINT; warm starts. Small meshes
// (2/8, fixed), seconds per solve.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tests/child_process.h"

namespace {

using nlohmann::json;

const std::string kData = std::string(TTC_SOURCE_DIR) + "/tests/data/batch";

std::string Folder(const std::string& name) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/batch_" + name + "_" +
                          std::to_string(getpid());
  std::system(("rm -rf '" + dir + "'").c_str());
  return dir;
}

bool Exists(const std::string& path) {
  struct stat s;
  return stat(path.c_str(), &s) == 0;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

using ttc::testing_process::StartTtc;
using ttc::testing_process::Wait;

struct ProcessRun {
  int exit_code;
  std::string output;
};
ProcessRun RunTtc(const std::vector<std::string>& args) {
  const std::string log = std::string(TTC_TEST_OUTPUT_DIR) + "/batch_test_" +
                          std::to_string(getpid()) + ".log";
  const int code = Wait(StartTtc(args, log));
  return {code, ReadAll(log)};
}

json Index(const std::string& dir) { return json::parse(ReadAll(dir + "/index.json")); }

// `ttc verify --json` of a scenario's solution: the checks it failed. On these 2/8
// meshes a solution is a feasible point of its transcription (defects, path, terminal,
// bounds, model range pass) but the mesh is far too coarse for the accuracy checks
// (propagation, dense path, local error), which is what the small meshes cost.
std::vector<std::string> VerifyFailures(const std::string& folder) {
  const std::string report = folder + "/verify.json";
  const int code = Wait(StartTtc({"verify", folder + "/solution.json", "--problem",
                                  folder + "/problem.json", "--json"},
                                 report));
  if (code != 0 && code != 3) return {"ttc verify exited " + std::to_string(code)};
  try {
    return json::parse(ReadAll(report))["failed"].get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    return {std::string("unreadable report: ") + e.what()};
  }
}

void ExpectFeasibleTranscription(const std::string& folder) {
  for (const std::string& failed : VerifyFailures(folder)) {
    EXPECT_TRUE(failed == "propagation" || failed == "dense path constraints" ||
                failed == "local error")
        << folder << ": ttc verify failed " << failed;
  }
}
json Row(const json& index, const std::string& id) {
  for (const json& r : index["rows"])
    if (r["id"] == id) return r;
  return nullptr;
}

// The scenario-file errors of tests/scenario_file_test.cc, through the command: exit 2,
// the field named, no output folder.
TEST(BatchCommand, BadScenarioFileExits2NamingTheFieldAndWritesNothing) {
  const std::string base = std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json";
  struct Case {
    json file;
    std::string field;
  };
  const json fields = {{"vehicle.mass_kg", {{"normal", {8664.0, 100.0}}}}};
  const std::vector<Case> cases = {
      {{{"format", "ttc-scenarios/1"},
        {"base", base},
        {"scenarios", json::array()},
        {"surprise", 1}},
       "surprise: unknown key"},
      {{{"format", "ttc-scenarios/1"},
        {"base", base},
        {"scenarios", {{{"id", "a"}, {"set", {{"vehicle.mass", 1.0}}}}}}},
       "scenarios[0].set.vehicle.mass: not in the base problem file"},
      {{{"format", "ttc-scenarios/1"},
        {"base", base},
        {"scenarios",
         {{{"id", "a"}, {"set", json::object()}},
          {{"id", "a"}, {"set", json::object()}}}}},
       "scenarios[1].id: \"a\": duplicate id"},
      {{{"format", "ttc-scenarios/1"},
        {"base", base},
        {"dispersions", {{"count", 0}, {"seed", 1}, {"fields", fields}}}},
       "dispersions.count: must be from 1"},
      {{{"format", "ttc-scenarios/1"},
        {"base", base},
        {"dispersions",
         {{"count", 2},
          {"seed", 1},
          {"fields", {{"vehicle.mass_kg", {{"normal", {8664.0, -1.0}}}}}}}}},
       "dispersions.fields.vehicle.mass_kg.normal: sd must be at least 0"},
      {{{"format", "ttc-scenarios/1"},
        {"base", base},
        {"dispersions",
         {{"count", 2},
          {"seed", 1},
          {"fields", {{"vehicle.mass_kg", {{"uniform", {9000.0, 8000.0}}}}}}}}},
       "dispersions.fields.vehicle.mass_kg.uniform: low must not be above high"},
  };
  for (const Case& c : cases) {
    const std::string out = Folder("bad");
    const std::string file = out + ".json";
    std::ofstream(file) << c.file.dump();
    const ProcessRun r = RunTtc({"batch", file, "--out", out});
    EXPECT_EQ(r.exit_code, 2) << c.field << "\n" << r.output;
    EXPECT_NE(r.output.find(c.field), std::string::npos) << r.output;
    EXPECT_FALSE(Exists(out)) << c.field << ": wrote " << out;
  }
}

TEST(BatchCommand, RefusesToOverwriteABatchWithoutResume) {
  const std::string out = Folder("overwrite");
  mkdir(out.c_str(), 0755);
  std::ofstream(out + "/index.json") << "{}";
  const ProcessRun r = RunTtc({"batch", kData + "/three.json", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--resume"), std::string::npos) << r.output;
  EXPECT_EQ(ReadAll(out + "/index.json"), "{}");
}

// Three scenarios, one with a negative mass: its row is the error `ttc solve` gives,
// naming vehicle.mass_kg; the other two are solved, feasible, and `ttc verify`'s
// feasibility checks pass them; --resume then has nothing to do.
TEST(BatchRun, BrokenScenarioIsAnErrorRowAndTheOthersSolve) {
  const std::string out = Folder("three");
  const ProcessRun r =
      RunTtc({"batch", kData + "/three.json", "--out", out, "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json index = Index(out);
  EXPECT_EQ(index["scenarios_total"], 3);
  ASSERT_EQ(index["rows"].size(), 3u);
  EXPECT_EQ(index["rows"][0]["id"], "nominal");  // scenario order, not finishing order
  EXPECT_EQ(index["rows"][1]["id"], "broken");
  const json broken = Row(index, "broken");
  EXPECT_EQ(broken["status"], "error");
  EXPECT_EQ(broken["exit_code"], 2);
  EXPECT_NE(broken["message"].get<std::string>().find("vehicle.mass_kg"),
            std::string::npos)
      << broken;
  EXPECT_TRUE(broken["v_tf"].is_null());
  for (const char* id : {"nominal", "heavy"}) {
    const json row = Row(index, id);
    EXPECT_EQ(row["status"], "ok") << row;
    EXPECT_TRUE(row["feasible"].get<bool>());
    EXPECT_GT(row["iterations"].get<int>(), 0);
    const std::string folder = out + "/" + id;
    EXPECT_TRUE(Exists(folder + "/problem.json") && Exists(folder + "/log.txt"));
    // --jobs counts solves: each runs one thread (ttc solve alone defaults to two).
    EXPECT_NE(ReadAll(folder + "/log.txt").find("evaluation threads 1\n"),
              std::string::npos)
        << ReadAll(folder + "/log.txt");
    ExpectFeasibleTranscription(folder);
    EXPECT_NEAR(json::parse(ReadAll(folder + "/solution.json"))["objective"]["value"]
                    .get<double>(),
                row["v_tf"].get<double>(), 0.0);
  }
  // A heavier vehicle lands faster (the same glide, more weight on the same wing).
  EXPECT_GT(Row(index, "heavy")["v_tf"].get<double>(),
            Row(index, "nominal")["v_tf"].get<double>());
  const std::string csv = ReadAll(out + "/index.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;

  const ProcessRun again =
      RunTtc({"batch", kData + "/three.json", "--out", out, "--resume"});
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("3 of 3 scenarios finished already"), std::string::npos)
      << again.output;
  EXPECT_EQ(Index(out), index);
}

// SIGINT while the third scenario solves: exit 130, the index holds the two finished
// and the third as interrupted; --resume solves only the third.
TEST(BatchRun, SigintStopsCleanlyAndResumeFinishes) {
  const std::string out = Folder("sigint");
  const std::string log = out + ".log";
  const pid_t pid = StartTtc({"batch", kData + "/three.json", "--out", out}, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool two_done = false;
  while (!two_done && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    try {
      two_done = Exists(out + "/index.json") && Index(out)["rows"].size() == 2;
    } catch (const json::exception&) {
      ADD_FAILURE() << "index.json was read half-written";
    }
  }
  ASSERT_TRUE(two_done) << ReadAll(log);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // heavy is solving
  kill(pid, SIGINT);
  ASSERT_EQ(Wait(pid), 130) << ReadAll(log);
  const json index = Index(out);
  ASSERT_EQ(index["rows"].size(), 3u) << index;
  EXPECT_EQ(Row(index, "nominal")["status"], "ok");
  EXPECT_EQ(Row(index, "broken")["status"], "error");
  EXPECT_EQ(Row(index, "heavy")["status"], "interrupted");
  EXPECT_EQ(Row(index, "heavy")["exit_code"], 130);

  const ProcessRun resumed =
      RunTtc({"batch", kData + "/three.json", "--out", out, "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const json after = Index(out);
  EXPECT_EQ(Row(after, "nominal"), Row(index, "nominal"));  // not solved again
  EXPECT_EQ(Row(after, "broken"), Row(index, "broken"));
  EXPECT_EQ(Row(after, "heavy")["status"], "ok") << Row(after, "heavy");
  EXPECT_NE(resumed.output.find("2 of 3 scenarios finished already"), std::string::npos)
      << resumed.output;
}

// --warm-start: each later scenario starts from the nearest one solved (9200 kg from
// 8700 kg rather than 8664 kg), and is solved to a feasible point.
TEST(BatchRun, WarmStartsFromTheNearestSolvedScenario) {
  const std::string out = Folder("warm");
  const ProcessRun r =
      RunTtc({"batch", kData + "/warm.json", "--out", out, "--warm-start"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json index = Index(out);
  EXPECT_EQ(Row(index, "nominal")["warm_started_from"], "");
  EXPECT_EQ(Row(index, "near")["warm_started_from"], "nominal");
  EXPECT_EQ(Row(index, "far")["warm_started_from"], "near");
  for (const json& row : index["rows"]) {
    EXPECT_EQ(row["status"], "ok") << row;
    const std::string folder = out + "/" + row["id"].get<std::string>();
    ExpectFeasibleTranscription(folder);
  }
}

}  // namespace
