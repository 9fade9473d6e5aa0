// `ttc verify` on the 6/24 solution the solve test writes (ctest fixture): the report,
// a hand-moved node flagged at its segment, and damaged files refused with exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "problems/hl20/attitude.h"
#include "problems/hl20/dynamics.h"

namespace {

using nlohmann::json;

const std::string kSolution =
    std::string(TTC_TEST_OUTPUT_DIR) + "/solve_6_24/solution.json";

int RunTtc(const std::string& args) {
  const int status = std::system((std::string(TTC_BINARY) + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

std::string Scratch(const std::string& name) {
  return std::string(TTC_TEST_OUTPUT_DIR) + "/verify_command_" + name;
}

TEST(VerifyCommand, ReportsEveryCheckOfTheSolvedFile) {
  const std::string report = Scratch("report.json");
  const int code = RunTtc("verify " + kSolution + " --json > " + report);
  ASSERT_TRUE(code == 0 || code == 3) << code;
  const json r = ReadJson(report);
  EXPECT_EQ(code == 0, r["within_tolerances"].get<bool>());
  EXPECT_EQ(r["scheme"], "two-timescale 6/24");
  // The solve's own feasibility numbers come back from the file alone.
  EXPECT_LE(r["residuals"]["defect"]["value"].get<double>(), 1e-6);
  EXPECT_LE(r["residuals"]["path"]["value"].get<double>(), 1e-6);
  EXPECT_EQ(r["propagation"]["states"].size(), 13u);
  EXPECT_EQ(r["propagation"]["relative_tolerance"].get<double>(), 1e-10);
  EXPECT_GT(r["propagation"]["steps"].get<int>(), 100);
  EXPECT_EQ(r["dense_path"]["points"].get<int>(), 20 * 24 + 1);
  EXPECT_EQ(r["dense_path"]["per_constraint"].size(),
            4u);  // alpha, gamma_rate, |e|, beta
  // The default problem stays inside TM-4302's data range at every dense point.
  ASSERT_EQ(r["model_range"]["per_quantity"].size(), 2u);
  EXPECT_EQ(r["model_range"]["points"].get<int>(), 20 * 24 + 1);
  for (const json& q : r["model_range"]["per_quantity"]) {
    EXPECT_EQ(q["largest_excursion"].get<double>(), 0.0) << q.dump();
    EXPECT_GE(q["min"].get<double>(), q["lower"].get<double>()) << q.dump();
    EXPECT_LE(q["max"].get<double>(), q["upper"].get<double>()) << q.dump();
  }
  for (const json& f : r["failed"]) EXPECT_NE(f, "model validity range");
  for (const json& e : r["propagation"]["states"]) {
    EXPECT_TRUE(e["max_scaled"].is_number()) << e.dump();  // finite, not null
  }
}

// --second-order: the reduced Hessian's eigenvalues beside the first-order figures.
TEST(VerifyCommand, SecondOrderReportsTheReducedHessiansEigenvalues) {
  const std::string report = Scratch("second_order.json");
  const int code = RunTtc("verify " + kSolution + " --json --second-order > " + report);
  ASSERT_TRUE(code == 0 || code == 3) << code;
  const json r = ReadJson(report);
  ASSERT_TRUE(r["optimality"].contains("second_order")) << r["optimality"].dump();
  const json& s = r["optimality"]["second_order"];
  EXPECT_GT(s["dimension"].get<int>(), 0);
  EXPECT_LE(s["smallest_eigenvalue"].get<double>(),
            s["largest_eigenvalue"].get<double>());
  EXPECT_GE(s["negative_eigenvalues"].get<int>(), 0);
  EXPECT_LE(s["negative_eigenvalues"].get<int>(), s["dimension"].get<int>());
  const std::string plain = Scratch("first_order_only.json");
  ASSERT_EQ(RunTtc("verify " + kSolution + " --json > " + plain), code);
  EXPECT_FALSE(ReadJson(plain)["optimality"].contains("second_order"));
}

// The stiffness report (docs/stiffness.md) beside the local error: every segment of
// each group, |lambda| h the largest |lambda| at its nodes times its length.
TEST(VerifyCommand, StiffnessPerSegmentOfEachGroup) {
  const std::string report = Scratch("stiffness.json");
  ASSERT_EQ(RunTtc("verify " + kSolution + " --json > " + report), 3);
  const json r = ReadJson(report);
  const json& st = r["stiffness"];
  ASSERT_EQ(st["groups"].size(), 2u);
  EXPECT_EQ(st["groups"][0]["group"], "translational");
  EXPECT_EQ(st["groups"][0]["segments"].size(), 6u);
  EXPECT_EQ(st["groups"][1]["segments"].size(), 24u);
  EXPECT_EQ(st["groups"][1]["nodes"].size(), 49u);
  for (const json& g : st["groups"]) {
    double largest = 0;
    for (const json& s : g["segments"]) {
      const double h = s["t_end"].get<double>() - s["t_start"].get<double>();
      const double lambda = s["max_abs_lambda"].get<double>();
      EXPECT_NEAR(s["max_abs_lambda_h"].get<double>(), lambda * h, 1e-12 * lambda * h);
      EXPECT_NEAR(std::hypot(s["lambda_of_max_abs"][0].get<double>(),
                             s["lambda_of_max_abs"][1].get<double>()),
                  lambda, 1e-12 * lambda);
      EXPECT_LE(s["max_real_lambda"].get<double>(), lambda);
      largest = std::max(largest, s["max_abs_lambda_h"].get<double>());
    }
    EXPECT_EQ(g["max_abs_lambda_h"].get<double>(), largest);
  }
}

TEST(VerifyCommand, LocalErrorPerSegmentOfEachGroupAndItsTolerance) {
  const std::string report = Scratch("local_error.json");
  ASSERT_EQ(RunTtc("verify " + kSolution + " --json > " + report), 3);
  const json r = ReadJson(report);
  const json& le = r["local_error"];
  EXPECT_EQ(r["tolerances"]["max_scaled_local_error"].get<double>(), 1e-4);
  ASSERT_EQ(le["groups"].size(), 2u);
  EXPECT_EQ(le["groups"][0]["group"], "translational");
  EXPECT_EQ(le["groups"][0]["segments"].size(), 6u);
  EXPECT_EQ(le["groups"][1]["segments"].size(), 24u);
  const double T = r["final_time"].get<double>();
  for (const json& g : le["groups"]) {
    EXPECT_EQ(g["segments"].front()["t_start"].get<double>(), 0.0);
    EXPECT_NEAR(g["segments"].back()["t_end"].get<double>(), T, 1e-9 * T);
    double largest = 0;
    for (const json& e : g["segments"]) {
      ASSERT_TRUE(e["max_scaled"].is_number()) << e.dump();
      largest = std::max(largest, e["max_scaled"].get<double>());
    }
    EXPECT_EQ(g["max_scaled"].get<double>(), largest);
  }
  // The 6/24 rotational grid does not resolve the body rates: far above 1e-4.
  const std::vector<std::string> failed = r["failed"];
  EXPECT_NE(std::find(failed.begin(), failed.end(), "local error"), failed.end());

  const std::string loose = Scratch("local_error_loose.json");
  ASSERT_EQ(
      RunTtc("verify " + kSolution + " --json --local-error-tolerance 1e3 > " + loose),
      3);  // propagation still fails
  const std::vector<std::string> loose_failed = ReadJson(loose)["failed"];
  EXPECT_EQ(std::find(loose_failed.begin(), loose_failed.end(), "local error"),
            loose_failed.end());
  EXPECT_EQ(RunTtc("verify " + kSolution + " --local-error-tolerance -1 2>/dev/null"), 2);
  EXPECT_EQ(RunTtc("verify " + kSolution + " --local-error-points 0 2>/dev/null"), 2);
}

TEST(VerifyCommand, MovedNodeIsFlaggedAtItsSegment) {
  json s = ReadJson(kSolution);
  // Rotational centre node of segment 13 (node 27) belongs to that segment alone.
  s["nodes"]["rotational"]["x"][27][1] =
      s["nodes"]["rotational"]["x"][27][1].get<double>() + 0.01;
  const std::string file = Scratch("moved_node.json");
  std::ofstream(file) << s.dump(1);
  const std::string report = Scratch("moved_node_report.json");
  EXPECT_EQ(RunTtc("verify " + file + " --json > " + report), 3);
  const json r = ReadJson(report);
  EXPECT_FALSE(r["within_tolerances"].get<bool>());
  const std::string where = r["residuals"]["defect"]["where"];
  EXPECT_EQ(where.rfind("defect/rotational/13:", 0), 0u) << where;
  EXPECT_GT(r["residuals"]["defect"]["value"].get<double>(), 1e-3);
}

// A hand-made file: the solved 6/24 trajectory with the attitude at one rotational node
// turned so that beta = 10.5 deg there (alpha and bank kept), half a degree into the
// region where TM-4302's fits hold their edge value.
TEST(VerifyCommand, BetaOutsideTheAeroDatabaseExitsThreeNamingThePoint) {
  json s = ReadJson(kSolution);
  // Rotational node 20 is translational node 5 (ratio 4): both groups' states are
  // the file's own values there, and its time is a dense check point.
  const int rotational_node = 20, translational_node = 5;
  const json& xs = s["nodes"]["translational"]["x"][translational_node];
  json& xr = s["nodes"]["rotational"]["x"][rotational_node];
  const double gamma = xs[ttc::hl20::kGamma].get<double>();
  const double psi = xs[ttc::hl20::kPsi].get<double>();
  double e[4];
  for (int i = 0; i < 4; ++i) e[i] = xr[3 + i].get<double>();
  const ttc::hl20::AerodynamicAngles<double> before =
      ttc::hl20::AnglesFromStates(gamma, psi, e);
  ASSERT_LT(std::abs(before.beta), 5 * ttc::kRadPerDeg);
  ttc::hl20::QuaternionFromAngles(gamma, psi, before.alpha, 10.5 * ttc::kRadPerDeg,
                                  before.sigma, e);
  const ttc::hl20::AerodynamicAngles<double> after =
      ttc::hl20::AnglesFromStates(gamma, psi, e);
  ASSERT_NEAR(after.beta * ttc::kDegPerRad, 10.5, 1e-9);
  ASSERT_NEAR(after.alpha, before.alpha, 1e-12);
  for (int i = 0; i < 4; ++i) xr[3 + i] = e[i];
  const double t_node = s["nodes"]["rotational"]["t"][rotational_node].get<double>();

  const std::string file = Scratch("beta_10_5.json");
  std::ofstream(file) << s.dump(1);
  const std::string report = Scratch("beta_10_5_report.json");
  EXPECT_EQ(RunTtc("verify " + file + " --json > " + report), 3);
  const json r = ReadJson(report);
  EXPECT_NE(std::find(r["failed"].begin(), r["failed"].end(), "model validity range"),
            r["failed"].end())
      << r["failed"].dump();
  const json& beta = r["model_range"]["per_quantity"][1];
  ASSERT_EQ(beta["quantity"], "beta_deg");
  EXPECT_NEAR(beta["value_at_largest_excursion"].get<double>(), 10.5, 1e-6);
  EXPECT_NEAR(beta["largest_excursion"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(beta["t"].get<double>(), t_node, 1e-9);
  EXPECT_EQ(r["model_range"]["per_quantity"][0]["largest_excursion"].get<double>(), 0.0);

  // The text report names the point too.
  const std::string text = Scratch("beta_10_5_report.txt");
  EXPECT_EQ(RunTtc("verify " + file + " > " + text), 3);
  std::ifstream in(text);
  const std::string out((std::istreambuf_iterator<char>(in)), {});
  char at[64];
  std::snprintf(at, sizeof at, "10.5000 at t = %.3f s", t_node);
  EXPECT_NE(out.find(at), std::string::npos) << at << "\n" << out;
  EXPECT_NE(out.find("model validity range"), std::string::npos) << out;
}

TEST(VerifyCommand, DamagedFilesExitTwoNamingTheField) {
  const json good = ReadJson(kSolution);
  struct Case {
    std::string name, field;
    std::function<void(json&)> mutate;
  };
  const std::vector<Case> cases = {
      {"unknown_key", "status.note", [](json& j) { j["status"]["note"] = "hi"; }},
      {"missing", "final_time", [](json& j) { j.erase("final_time"); }},
      {"wrong_type", "nodes.rotational.x[3][2]",
       [](json& j) { j["nodes"]["rotational"]["x"][3][2] = "0.5"; }},
      {"nan", "control_points.u[4][1]",
       [](json& j) { j["control_points"]["u"][4][1] = nullptr; }},
      {"short_row", "nodes.translational.x[2]",
       [](json& j) { j["nodes"]["translational"]["x"][2].erase(0); }},
      {"segments", "nodes.rotational.t",
       [](json& j) { j["scheme"]["groups"][1]["segments"] = 12; }},
      // Solved on the smoothed variant, checked against the problem's exact model.
      {"other_aero_model", "model.aero",
       [](json& j) {
         j["model"]["aero"] =
             "NASA TM-4302 with |x| smoothed to sqrt(x^2 + e^2) - e, e = 1 deg";
       }},
  };
  for (const Case& c : cases) {
    json j = good;
    c.mutate(j);
    const std::string file = Scratch(c.name + ".json");
    std::ofstream(file) << j.dump(1);
    const std::string err = Scratch(c.name + ".err");
    EXPECT_EQ(RunTtc("verify " + file + " > " + Scratch(c.name + ".out") + " 2> " + err),
              2)
        << c.name;
    std::ifstream in(err);
    const std::string message((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NE(message.find(c.field), std::string::npos) << c.name << ": " << message;
    std::ifstream out(Scratch(c.name + ".out"));
    EXPECT_EQ(out.peek(), std::ifstream::traits_type::eof())
        << c.name << " printed a report";
  }
  std::ofstream(Scratch("literal_nan.json")) << "{\"format\": NaN}";
  EXPECT_EQ(RunTtc("verify " + Scratch("literal_nan.json") + " 2>/dev/null"), 2);
  EXPECT_EQ(RunTtc("verify /nonexistent/solution.json 2>/dev/null"), 2);
}

}  // namespace
