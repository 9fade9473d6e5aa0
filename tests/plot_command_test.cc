// `ttc plot` on the 6/24 solution the solve test writes (ctest fixture): every figure of
// the paper's Figs. 6-24, the spy plots and the summary as valid PNGs; bad input writes
// nothing. `ttc plot` on a batch folder: its pictures in DIR/plots, the failed
// scenarios counted.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "src/batch/batch_index.h"
#include "src/plot/plot.h"

namespace {

namespace fs = std::filesystem;

const std::string kSolution =
    std::string(TTC_TEST_OUTPUT_DIR) + "/solve_6_24/solution.json";

int RunTtc(const std::string& args) {
  const int status = std::system((std::string(TTC_BINARY) + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PlotCommand, WritesEveryFigureAsAValidPng) {
  const std::string out = std::string(TTC_TEST_OUTPUT_DIR) + "/plot_6_24";
  fs::remove_all(out);
  ASSERT_EQ(RunTtc("plot " + kSolution + " --out " + out + " > /dev/null"), 0);
  const std::vector<std::string> figures = {"fig06_altitude",
                                            "fig07_latitude",
                                            "fig08_longitude",
                                            "fig09_velocity",
                                            "fig10_flight_path_angle",
                                            "fig11_azimuth",
                                            "fig12_latitude_vs_longitude",
                                            "fig13_roll_rate",
                                            "fig14_pitch_rate",
                                            "fig15_yaw_rate",
                                            "fig16_quaternion",
                                            "fig17_quaternion_norm",
                                            "fig18_angle_of_attack",
                                            "fig19_sideslip",
                                            "fig20_bank",
                                            "fig21_upper_body_flaps",
                                            "fig22_lower_body_flaps",
                                            "fig23_elevons",
                                            "fig24_rudder",
                                            "mesh",
                                            "local_error",
                                            "costates_translational",
                                            "costates_rotational"};
  for (const std::string& f : figures) {
    const auto [w, h] = ttc::PngSize(out + "/" + f + ".png");
    EXPECT_EQ(w, 800u) << f;
    EXPECT_EQ(h, 560u) << f;
    // Curves, points and labels, not an empty frame (an empty 800x560 plot is ~10 KB).
    EXPECT_GT(fs::file_size(out + "/" + f + ".png"), 15000u) << f;
  }
  const auto [sw, sh] = ttc::PngSize(out + "/jacobian_sparsity.png");
  EXPECT_EQ(sw, 1400u);
  EXPECT_EQ(sh, 760u);
  const auto [mw, mh] = ttc::PngSize(out + "/summary.png");
  EXPECT_EQ(mw, 1600u);
  EXPECT_GT(mh, 1000u);
  std::ifstream index(out + "/index.html");
  const std::string html((std::istreambuf_iterator<char>(index)), {});
  for (const std::string& f : figures) {
    EXPECT_NE(html.find(f + ".png"), std::string::npos) << f;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}),
            static_cast<long>(figures.size() + 3));
}

// --out relative to the working folder (gnuplot runs in the output's temporary folder,
// so a path relative to where ttc was started must not be prefixed to its script).
TEST(PlotCommand, RelativeOutputFolderWorks) {
  const std::string parent = std::string(TTC_TEST_OUTPUT_DIR) + "/plot_relative";
  fs::remove_all(parent);
  fs::create_directories(parent);
  const std::string command = "cd " + parent + " && " + std::string(TTC_BINARY) +
                              " plot " + kSolution + " --out figures > /dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  const auto [w, h] = ttc::PngSize(parent + "/figures/fig06_altitude.png");
  EXPECT_EQ(w, 800u);
  EXPECT_EQ(h, 560u);
}

TEST(PlotCommand, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/plot_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir + "/broken.json") << "{\"format\": \"hl20-collocation-solution/1\"}";
  EXPECT_EQ(RunTtc("plot " + dir + "/broken.json --out " + dir + "/out 2>/dev/null"), 2);
  EXPECT_FALSE(fs::exists(dir + "/out"));
  EXPECT_EQ(RunTtc("plot /nonexistent.json --out " + dir + "/out 2>/dev/null"), 2);
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(PlotCommand, BatchFolderGetsHistogramAndFieldPicturesInPlots) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/plot_batch";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<ttc::IndexRow> rows(3);
  const double masses[] = {8600.0, 8700.0, 8800.0};
  for (int k = 0; k < 3; ++k) {
    rows[k].id = "d0" + std::to_string(k + 1);
    rows[k].status = k == 1 ? "infeasible" : "ok";
    rows[k].feasible = k != 1;
    rows[k].v_tf = 98.0 + k;
    rows[k].set["vehicle.mass_kg"] = masses[k];
  }
  ttc::WriteIndex(dir, "s.json", 3, {"vehicle.mass_kg"}, rows);
  ASSERT_EQ(RunTtc("plot " + dir + " > " + dir + "/out.txt"), 0);
  EXPECT_NE(ReadText(dir + "/out.txt").find("3 scenarios, 1 failed"), std::string::npos)
      << ReadText(dir + "/out.txt");
  for (const std::string stem : {"v_tf_histogram", "v_tf_vs_vehicle.mass_kg"}) {
    const auto [w, h] = ttc::PngSize(dir + "/plots/" + stem + ".png");
    EXPECT_EQ(w, 800u) << stem;
    EXPECT_EQ(h, 560u) << stem;
  }
  const std::string csv = ReadText(dir + "/plots/batch_points.csv");
  EXPECT_NE(csv.find("d02,infeasible,false,true,99.0,8700.0\n"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find("d03,ok,true,false,100.0,8800.0\n"), std::string::npos) << csv;
}

TEST(PlotCommand, FolderWithoutIndexOrSolutionWithoutOutExitsTwo) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/plot_not_batch";
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_EQ(RunTtc("plot " + dir + " 2>/dev/null"), 2);
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_EQ(RunTtc("plot " + kSolution + " 2>/dev/null"), 2);  // no --out
}

}  // namespace
