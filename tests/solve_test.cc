// End to end: `ttc solve` on a reduced mesh converges, and the returned point is checked
// from the solution file alone, without the solver's own report.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "problems/hl20/attitude.h"
#include "problems/hl20/dynamics.h"
#include "problems/hl20/hl20_problem.h"
#include "src/feasibility.h"
#include "src/scheme.h"
#include "src/transcription.h"

namespace ttc {
namespace {

int RunTtc(const std::string& args) {
  const int status = std::system((std::string(TTC_BINARY) + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(Solve, ReducedMeshConvergesAndIsFeasibleFromTheFile) {
  const std::string out = std::string(TTC_TEST_OUTPUT_DIR) + "/solve_6_24";
  ASSERT_EQ(
      RunTtc("solve " + std::string(TTC_SOURCE_DIR) +
             "/problems/hl20/hl20.json --segments 6 --ratio 4 --quiet --out " + out),
      0);
  const nlohmann::json s = ReadJson(out + "/solution.json");
  ASSERT_TRUE(s["status"]["converged"].get<bool>());
  ASSERT_TRUE(s["status"]["feasible"].get<bool>());

  // Rebuild the problem from the file's numbers only and evaluate everything afresh.
  const hl20::Hl20Problem problem;
  const Scheme scheme{s["scheme"]["name"],
                      {s["scheme"]["groups"][0]["segments"].get<int>(),
                       s["scheme"]["groups"][1]["segments"].get<int>()}};
  auto layout = MakeLayout(problem.spec(), scheme);
  auto map = MakeCrossGridMap(*layout);
  *layout->final_time() = s["final_time"].get<double>();
  for (int g = 0; g < 2; ++g) {
    const auto& x = s["nodes"][problem.spec().groups[g].name]["x"];
    ASSERT_EQ(static_cast<int>(x.size()), layout->grid(g).num_nodes());
    for (int n = 0; n < layout->grid(g).num_nodes(); ++n) {
      for (int k = 0; k < layout->num_states(g); ++k)
        layout->state(g, n)[k] = x[n][k].get<double>();
    }
  }
  const auto& u = s["control_points"]["u"];
  ASSERT_EQ(static_cast<int>(u.size()), layout->num_control_points());
  for (int p = 0; p < layout->num_control_points(); ++p) {
    for (int k = 0; k < layout->num_controls(); ++k)
      layout->control(p)[k] = u[p][k].get<double>();
  }
  Transcription t = BuildTranscription(problem, *map, layout.get(), {});
  const FeasibilityReport r = CheckFeasibility(t);
  EXPECT_LE(r.defect.value, 1e-6) << r.defect.where;
  EXPECT_LE(r.path.value, 1e-6) << r.path.where;
  EXPECT_LE(r.terminal.value, 1e-6) << r.terminal.where;
  EXPECT_LE(r.bound.value, 1e-6) << r.bound.where;

  // And directly, without the residual code: boundary conditions, sink rate, alpha and
  // |e| at every node, d(gamma)/dt >= 0 at the rotational nodes, the touchdown floor.
  const double d = kRadPerDeg;
  const auto& xs = s["nodes"]["translational"]["x"];
  const auto& xr = s["nodes"]["rotational"]["x"];
  EXPECT_NEAR(xs[0][hl20::kPhi].get<double>(), 20 * d, 1e-12);
  EXPECT_NEAR(xs[0][hl20::kLambda].get<double>(), 20 * d, 1e-12);
  EXPECT_NEAR(xs[0][hl20::kPsi].get<double>(), 0.0, 1e-12);
  const auto& xf = xs[xs.size() - 1];
  EXPECT_NEAR(xf[hl20::kPhi].get<double>(), 20.1 * d, 1e-12);
  EXPECT_NEAR(xf[hl20::kLambda].get<double>(), 20.1 * d, 1e-12);
  EXPECT_NEAR(xf[hl20::kPsi].get<double>(), 90 * d, 1e-12);
  EXPECT_NEAR(xf[hl20::kH].get<double>(), 0.0, 1e-12);
  const double sink =
      xf[hl20::kV].get<double>() * std::sin(xf[hl20::kGamma].get<double>());
  EXPECT_GE(sink, -1.0 - 1e-6);
  EXPECT_LE(sink, 1e-6);
  const int ratio = scheme.segments[1] / scheme.segments[0];
  for (size_t n = 0; n < xr.size(); ++n) {
    double x[hl20::kNumStates];
    for (int k = 0; k < 7; ++k) x[6 + k] = xr[n][k].get<double>();
    const double norm =
        std::sqrt(x[9] * x[9] + x[10] * x[10] + x[11] * x[11] + x[12] * x[12]);
    EXPECT_GE(norm, 0.98 - 1e-6);
    EXPECT_LE(norm, 1.02 + 1e-6);
    if (n % ratio != 0) continue;  // translational states are nodes only here
    for (int k = 0; k < 6; ++k) x[k] = xs[n / ratio][k].get<double>();
    const hl20::AerodynamicAngles<double> a = hl20::AnglesFromStates(x[4], x[5], x + 9);
    EXPECT_GE(a.alpha, -1e-6) << n;
    EXPECT_LE(a.alpha, 15 * d + 1e-6) << n;
    double uu[7];
    const int p = 2 * static_cast<int>(n / ratio);  // control point at this coarse node
    for (int k = 0; k < 7; ++k) uu[k] = u[p][k].get<double>();
    double f[hl20::kNumStates];
    hl20::StateRates(hl20::Vehicle{}, x, uu, f);
    EXPECT_GE(f[hl20::kGamma], -1e-6) << n;
  }
  const double v_final = s["objective"]["value"].get<double>();
  EXPECT_LE(v_final, 105.2);
  EXPECT_NEAR(v_final, 100.39, 0.02 * 100.39);  // within 2% of the trim floor
}

TEST(Solve, BadProblemFilesExitWithTwoAndWriteNothing) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/bad_problem";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  std::ifstream in(std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json");
  const nlohmann::json good = nlohmann::json::parse(in);
  struct Case {
    std::string name;
    std::function<void(nlohmann::json&)> mutate;
  };
  const std::vector<Case> cases = {
      {"lower_above_upper",
       [](nlohmann::json& j) { j["state_bounds"]["h"]["lower"] = 20000.0; }},
      {"unknown_key",
       [](nlohmann::json& j) {
         j["state_bounds"]["hh"] = {{"lower", 0}, {"upper", 1}};
       }},
      {"missing_field", [](nlohmann::json& j) { j["vehicle"].erase("mass_kg"); }},
      {"wrong_type", [](nlohmann::json& j) { j["vehicle"]["mass_kg"] = "heavy"; }},
      {"guess_out_of_bounds",
       [](nlohmann::json& j) { j["guess"]["initial"]["V"] = 900.0; }},
      {"bad_segments", [](nlohmann::json& j) { j["scheme"]["segments"] = 0; }},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    c.mutate(j);
    const std::string file = dir + "/" + c.name + ".json";
    std::ofstream(file) << j.dump();
    const std::string out = dir + "/out_" + c.name;
    EXPECT_EQ(RunTtc("solve " + file + " --quiet --out " + out + " 2>/dev/null"), 2)
        << c.name;
    std::ifstream written(out + "/solution.json");
    EXPECT_FALSE(written.good()) << c.name << " wrote a solution file";
  }
  std::ofstream(dir + "/not_json.json") << "{ this is not json";
  EXPECT_EQ(
      RunTtc("solve " + dir + "/not_json.json --quiet --out " + dir + "/o 2>/dev/null"),
      2);
  EXPECT_EQ(
      RunTtc("solve " + dir + "/missing.json --quiet --out " + dir + "/o 2>/dev/null"),
      2);
}

}  // namespace
}  // namespace ttc
