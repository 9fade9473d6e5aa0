// `ttc batch --backend slurm` through a real one-node Slurm cluster
// (scripts/slurm-local.sh start). ctest label "slurm". Without a cluster the tests are
// skipped, unless TTC_REQUIRE_SLURM=1 (CI's Slurm run), where that is a failure.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tests/child_process.h"

namespace {

using nlohmann::json;

const std::string kData = std::string(TTC_SOURCE_DIR) + "/tests/data/batch";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Folder(const std::string& name) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/slurm_" + name + "_" +
                          std::to_string(getpid());
  std::system(("rm -rf '" + dir + "'").c_str());
  return dir;
}

using ttc::testing_process::StartTtc;
using ttc::testing_process::Wait;

json Row(const json& index, const std::string& id) {
  for (const json& r : index["rows"])
    if (r["id"] == id) return r;
  return nullptr;
}

class Slurm : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("sinfo -h -N -o %t 2>/dev/null | grep -q idle") != 0) {
      const char* require = std::getenv("TTC_REQUIRE_SLURM");
      if (require != nullptr && std::string(require) == "1")
        FAIL() << "no idle Slurm node (scripts/slurm-local.sh start)";
      GTEST_SKIP() << "no idle Slurm node (scripts/slurm-local.sh start)";
    }
  }
};

// The three-scenario batch through Slurm: the same rows, the same V(tf) to the last bit,
// as the local backend (the same solves, cold, one per task).
TEST_F(Slurm, SameVtfAsTheLocalBackend) {
  const std::string local = Folder("local"), slurm = Folder("array");
  ASSERT_EQ(Wait(StartTtc({"batch", kData + "/three.json", "--out", local, "--jobs", "2"},
                          local + ".log")),
            0)
      << ReadAll(local + ".log");
  ASSERT_EQ(Wait(StartTtc({"batch", kData + "/three.json", "--out", slurm, "--backend",
                           "slurm", "--array-concurrency", "2"},
                          slurm + ".log")),
            0)
      << ReadAll(slurm + ".log");
  const json a = json::parse(ReadAll(local + "/index.json"));
  const json b = json::parse(ReadAll(slurm + "/index.json"));
  ASSERT_EQ(b["rows"].size(), 3u);
  for (const char* id : {"nominal", "broken", "heavy"}) {
    EXPECT_EQ(Row(b, id)["status"], Row(a, id)["status"]) << id;
    EXPECT_EQ(Row(b, id)["exit_code"], Row(a, id)["exit_code"]) << id;
    EXPECT_EQ(Row(b, id)["v_tf"], Row(a, id)["v_tf"]) << id;
    EXPECT_EQ(Row(b, id)["iterations"], Row(a, id)["iterations"]) << id;
  }
  EXPECT_NE(Row(b, "broken")["message"].get<std::string>().find("vehicle.mass_kg"),
            std::string::npos);
}

// A task cancelled by scancel while it solves is reported as Slurm's doing.
TEST_F(Slurm, ScancelledTaskIsReportedAsCancelled) {
  const std::string out = Folder("scancel");
  const pid_t pid = StartTtc({"batch", kData + "/three.json", "--out", out, "--backend",
                              "slurm", "--array-concurrency", "1"},
                             out + ".log");
  // Task 0 (nominal, ~10 s) runs first; cancel it once its solve has started.
  std::string job;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const std::string text = ReadAll(out + "/slurm/sbatch.out");
    if (job.empty() && text.find('\n') != std::string::npos)
      job = text.substr(0, text.find_first_of(";\n"));
    if (!job.empty() && !ReadAll(out + "/nominal/log.txt").empty()) break;
  }
  ASSERT_FALSE(job.empty()) << ReadAll(out + ".log");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(std::system(("scancel " + job + "_0").c_str()), 0);
  ASSERT_EQ(Wait(pid), 0) << ReadAll(out + ".log");
  const json index = json::parse(ReadAll(out + "/index.json"));
  const json nominal = Row(index, "nominal");
  EXPECT_NE(nominal["status"], "ok") << nominal;
  EXPECT_NE(nominal["message"].get<std::string>().find("CANCELLED"), std::string::npos)
      << nominal;
  EXPECT_EQ(Row(index, "heavy")["status"], "ok") << index;
}

}  // namespace
