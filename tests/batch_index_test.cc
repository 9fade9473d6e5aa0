// src/batch/batch_index.cc: the index written and read back, CSV quoting, finished rows.
#include "src/batch/batch_index.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace ttc {
namespace {

TEST(BatchIndex, WritesJsonAndCsvAndReadsThemBack) {
  const std::string dir =
      std::string(TTC_TEST_OUTPUT_DIR) + "/batch_index_" + std::to_string(getpid());
  mkdir(dir.c_str(), 0755);
  IndexRow ok;
  ok.id = "a";
  ok.status = "ok";
  ok.v_tf = 98.5;
  ok.feasible = true;
  ok.wall_time_s = 1.5;
  ok.iterations = 120;
  ok.warm_started_from = "b";
  ok.message = "converged, feasible";
  ok.set["vehicle.mass_kg"] = 8700.0;
  IndexRow bad;
  bad.id = "b";
  bad.status = "error";
  bad.exit_code = 2;
  bad.message = "vehicle.mass_kg: must be positive";
  WriteIndex(dir, "s.json", 3, {"vehicle.mass_kg"}, {ok, bad});

  const std::vector<IndexRow> rows = ReadIndex(dir);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, "a");
  EXPECT_EQ(*rows[0].v_tf, 98.5);
  EXPECT_EQ(rows[0].iterations, 120);
  EXPECT_EQ(rows[0].warm_started_from, "b");
  EXPECT_EQ(rows[0].set.at("vehicle.mass_kg").get<double>(), 8700.0);
  EXPECT_FALSE(rows[1].v_tf.has_value());
  EXPECT_EQ(rows[1].exit_code, 2);

  std::ifstream csv(dir + "/index.csv");
  std::string header, first, second;
  std::getline(csv, header);
  std::getline(csv, first);
  std::getline(csv, second);
  EXPECT_EQ(header,
            "id,status,exit_code,v_tf,feasible,wall_time_s,iterations,warm_started_from,"
            "vehicle.mass_kg,message");
  EXPECT_EQ(first, "a,ok,0,98.5,true,1.5,120,b,8700.0,\"converged, feasible\"");
  EXPECT_EQ(second, "b,error,2,,false,0.0,0,,,vehicle.mass_kg: must be positive");
}

TEST(BatchIndex, NoIndexIsNoRowsAndAForeignFileIsAnError) {
  EXPECT_TRUE(ReadIndex("/nonexistent-folder").empty());
  const std::string dir =
      std::string(TTC_TEST_OUTPUT_DIR) + "/batch_index_bad_" + std::to_string(getpid());
  mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/index.json") << "{\"rows\": [{\"id\": 1}]}";
  EXPECT_THROW(ReadIndex(dir), std::runtime_error);
}

TEST(BatchIndex, FinishedRowsAreSolutionsAndBadInput) {
  IndexRow r;
  for (const char* s : {"ok", "infeasible"}) {
    r.status = s;
    EXPECT_TRUE(IsFinished(r)) << s;
  }
  r.status = "error";
  r.exit_code = 2;
  EXPECT_TRUE(IsFinished(r));
  r.exit_code = 139;  // a crash may not happen again
  EXPECT_FALSE(IsFinished(r));
  r.status = "interrupted";
  r.exit_code = 130;
  EXPECT_FALSE(IsFinished(r));
}

TEST(CsvField, QuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"x\""), "\"say \"\"x\"\"\"");
}

}  // namespace
}  // namespace ttc
