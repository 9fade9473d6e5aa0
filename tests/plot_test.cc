// gnuplot figures: valid PNGs of the requested size, the summary page, and nothing left
// behind when gnuplot fails.
#include "src/plot/plot.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace ttc {
namespace {

namespace fs = std::filesystem;

std::string FreshFolder(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

PlotRequest SmallRequest() {
  PlotRequest r;
  Figure f{"sine", "a sine", "time [s]", "y [-]", {}};
  Series line{"sin", Series::kLine, 0, {}, {}};
  Series points{"nodes", Series::kPoints, 0, {}, {}};
  for (int k = 0; k <= 100; ++k) {
    line.x.push_back(0.1 * k);
    line.y.push_back(std::sin(0.1 * k));
    if (k % 10 == 0) {
      points.x.push_back(0.1 * k);
      points.y.push_back(std::sin(0.1 * k));
    }
  }
  f.series = {line, points};
  r.figures = {f};
  r.spy = {{"diagonal", 50, 40, {}}};
  for (int k = 0; k < 40; ++k) r.spy[0].nonzeros.emplace_back(k, k);
  r.page_title = "test";
  return r;
}

TEST(Plot, WritesValidPngsAndTheSummaryPage) {
  const std::string dir = FreshFolder("plot_ok");
  const std::vector<std::string> written = RenderPlots(SmallRequest(), dir);
  EXPECT_EQ(written.size(), 4u);  // sine, spy, summary, index.html
  const auto [w, h] = PngSize(dir + "/sine.png");
  EXPECT_EQ(w, 800u);
  EXPECT_EQ(h, 560u);
  const auto [sw, sh] = PngSize(dir + "/jacobian_sparsity.png");
  EXPECT_EQ(sw, 700u);
  EXPECT_EQ(sh, 760u);
  EXPECT_GT(fs::file_size(dir + "/sine.png"), 5000u);  // more than an empty canvas
  const auto [mw, mh] = PngSize(dir + "/summary.png");
  EXPECT_EQ(mw, 1600u);
  EXPECT_GT(mh, 300u);
  std::ifstream index(dir + "/index.html");
  std::string html((std::istreambuf_iterator<char>(index)), {});
  EXPECT_NE(html.find("<img src=\"sine.png\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"summary.png\""), std::string::npos);
  // No temporary folder left behind.
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
}

TEST(Plot, FailingGnuplotLeavesNothingBehind) {
  const std::string dir = FreshFolder("plot_fail");
  setenv("TTC_GNUPLOT", "/bin/false", 1);
  EXPECT_THROW(RenderPlots(SmallRequest(), dir), PlotError);
  setenv("TTC_GNUPLOT", "/nonexistent/gnuplot", 1);
  EXPECT_THROW(RenderPlots(SmallRequest(), dir), PlotError);
  unsetenv("TTC_GNUPLOT");
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Plot, PngSizeRefusesOtherFiles) {
  const std::string file = testing::TempDir() + "/not.png";
  std::ofstream(file) << "GIF89a, not a PNG at all";
  EXPECT_THROW(PngSize(file), PlotError);
  EXPECT_THROW(PngSize(testing::TempDir() + "/missing.png"), PlotError);
}

}  // namespace
}  // namespace ttc
