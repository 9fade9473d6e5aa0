// Pictures of a batch folder: which scenarios count as failed, where their marks go,
// the field values taken from the index or the materialized problem file, the histogram's
// counts, the points CSV; PNGs from gnuplot when it is installed.
#include "src/plot/batch_plot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "src/batch/batch_index.h"

namespace ttc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

IndexRow Row(const std::string& id, const std::string& status, bool feasible,
             std::optional<double> v_tf, std::map<std::string, json> set) {
  IndexRow r;
  r.id = id;
  r.status = status;
  r.feasible = feasible;
  r.v_tf = v_tf;
  r.set = std::move(set);
  r.exit_code = status == "ok" ? 0 : status == "infeasible" ? 3 : 2;
  return r;
}

// Five scenarios: three ok (one, "nominal", sets nothing: its mass is in its
// problem.json), one infeasible with a V(tf), one bad-input error without one.
std::string WriteBatchFolder(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir + "/nominal");
  std::ofstream(dir + "/nominal/problem.json")
      << R"({"vehicle": {"mass_kg": 8664.0}, "initial_conditions": {"psi_deg": 0.0}})";
  const std::vector<IndexRow> rows = {
      Row("nominal", "ok", true, 99.0, {}),
      Row("d01", "ok", true, 98.0, {{"vehicle.mass_kg", 8600.0}}),
      Row("d02", "ok", true, 101.0,
          {{"vehicle.mass_kg", 8800.0}, {"initial_conditions.psi_deg", 2.5}}),
      Row("d03", "infeasible", false, 97.5, {{"vehicle.mass_kg", 8700.0}}),
      Row("d04", "error", false, std::nullopt, {{"vehicle.mass_kg", -1.0}}),
  };
  WriteIndex(dir, "scenarios.json", 5, {"vehicle.mass_kg", "initial_conditions.psi_deg"},
             rows);
  return dir;
}

const Figure* FindFigure(const BatchPlot& plot, const std::string& stem) {
  for (const Figure& f : plot.request.figures)
    if (f.stem == stem) return &f;
  return nullptr;
}

TEST(BatchPlot, FailedScenariosAreMarkedBelowEveryOkPoint) {
  const BatchPlot plot = BuildBatchPlot(WriteBatchFolder("batch_plot_marks"));
  EXPECT_EQ(plot.fields,
            (std::vector<std::string>{"initial_conditions.psi_deg", "vehicle.mass_kg"}));
  ASSERT_EQ(plot.points.size(), 5u);
  EXPECT_FALSE(plot.points[0].failed());
  EXPECT_TRUE(plot.points[3].failed());  // infeasible, although it has a V(tf)
  EXPECT_TRUE(plot.points[4].failed());

  const Figure* mass = FindFigure(plot, "v_tf_vs_vehicle.mass_kg");
  ASSERT_NE(mass, nullptr);
  ASSERT_EQ(mass->series.size(), 2u);
  // The nominal scenario's mass comes from its problem.json.
  EXPECT_EQ(mass->series[0].x, (std::vector<double>{8664.0, 8600.0, 8800.0}));
  EXPECT_EQ(mass->series[0].y, (std::vector<double>{99.0, 98.0, 101.0}));
  EXPECT_EQ(mass->series[1].x, (std::vector<double>{8700.0, -1.0}));
  EXPECT_EQ(mass->series[1].style, Series::kCrosses);
  // Below the lowest ok V(tf), even for d03 whose own V(tf) (97.5) is lower still.
  for (double y : mass->series[1].y) EXPECT_LT(y, 98.0);
  EXPECT_EQ(mass->series[1].y[0], mass->series[1].y[1]);
  EXPECT_NE(mass->title.find("2 failed"), std::string::npos) << mass->title;

  // Only nominal (problem.json) and d02 know the heading; both ok: no failed series.
  const Figure* psi = FindFigure(plot, "v_tf_vs_initial_conditions.psi_deg");
  ASSERT_NE(psi, nullptr);
  ASSERT_EQ(psi->series.size(), 1u);
  EXPECT_EQ(psi->series[0].x, (std::vector<double>{0.0, 2.5}));

  // The failed scenarios are named on the page.
  std::string notes;
  for (const std::string& n : plot.request.page_notes) notes += n;
  EXPECT_NE(notes.find("d03 (infeasible, not feasible)"), std::string::npos) << notes;
  EXPECT_NE(notes.find("d04 (error, not feasible)"), std::string::npos) << notes;
}

TEST(BatchPlot, HistogramCountsEveryOkScenarioOnce) {
  const BatchPlot plot = BuildBatchPlot(WriteBatchFolder("batch_plot_histogram"));
  const Figure* h = FindFigure(plot, "v_tf_histogram");
  ASSERT_NE(h, nullptr);
  ASSERT_EQ(h->series.size(), 1u);
  const Series& s = h->series[0];
  // The outline goes 0, c0, c0, 0, c1, c1, 0, ...: the bars' tops are pairs.
  double total = 0;
  for (size_t k = 1; k + 1 < s.y.size(); k += 3) {
    EXPECT_EQ(s.y[k], s.y[k + 1]);
    total += s.y[k];
  }
  EXPECT_EQ(total, 3.0);
  EXPECT_EQ(s.x.front(), 98.0);
  EXPECT_DOUBLE_EQ(s.x.back(), 101.0);
  EXPECT_NE(h->title.find("3 ok"), std::string::npos) << h->title;
  EXPECT_NE(h->title.find("2 failed"), std::string::npos) << h->title;
}

TEST(BatchPlot, PointsCsvHasOneRowPerScenarioWithTheFailedFlag) {
  const BatchPlot plot = BuildBatchPlot(WriteBatchFolder("batch_plot_csv"));
  std::istringstream csv(BatchPointsCsv(plot));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0],
            "id,status,feasible,failed,v_tf,initial_conditions.psi_deg,vehicle.mass_kg");
  EXPECT_EQ(lines[1], "nominal,ok,true,false,99.0,0.0,8664.0");
  EXPECT_EQ(lines[4], "d03,infeasible,false,true,97.5,,8700.0");
  EXPECT_EQ(lines[5], "d04,error,false,true,,,-1.0");
}

TEST(BatchPlot, RefusesAFolderWithoutAnIndexOrWithoutAnOkScenario) {
  const std::string empty = testing::TempDir() + "/batch_plot_empty";
  fs::remove_all(empty);
  fs::create_directories(empty);
  EXPECT_FALSE(IsBatchFolder(empty));
  EXPECT_THROW(BuildBatchPlot(empty), std::runtime_error);
  std::ofstream(empty + "/index.json") << "{\"rows\": 3}";
  EXPECT_TRUE(IsBatchFolder(empty));
  EXPECT_THROW(BuildBatchPlot(empty), std::runtime_error);
  WriteIndex(empty, "s.json", 1, {}, {Row("a", "error", false, std::nullopt, {})});
  EXPECT_THROW(BuildBatchPlot(empty), PlotError);
}

TEST(BatchPlot, RendersPngsAndTheCsvWhenGnuplotIsThere) {
  if (std::system("command -v gnuplot > /dev/null") != 0) GTEST_SKIP() << "no gnuplot";
  const std::string dir = WriteBatchFolder("batch_plot_render");
  const BatchPlot plot = BuildBatchPlot(dir);
  const std::string out = dir + "/plots";
  fs::create_directories(out);
  const std::vector<std::string> written = RenderBatchPlots(plot, out);
  // 3 figures, the summary, index.html, the CSV.
  EXPECT_EQ(written.size(), 6u);
  for (const std::string stem : {"v_tf_histogram", "v_tf_vs_vehicle.mass_kg",
                                 "v_tf_vs_initial_conditions.psi_deg"}) {
    const auto [w, h] = PngSize(out + "/" + stem + ".png");
    EXPECT_EQ(w, 800u) << stem;
    EXPECT_EQ(h, 560u) << stem;
    EXPECT_GT(fs::file_size(out + "/" + stem + ".png"), 5000u) << stem;
  }
  std::ifstream csv(out + "/batch_points.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), {});
  EXPECT_EQ(text, BatchPointsCsv(plot));
}

}  // namespace
}  // namespace ttc
