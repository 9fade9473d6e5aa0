// The `ttc` command line, run as a separate process.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "aero/tm4302.h"
#include "problems/hl20/trim.h"

namespace {

struct ProcessResult {
  int exit_code;
  std::string out;
};

// `out` is stdout, and stderr too with `with_stderr`.
ProcessResult RunTtc(const std::string& args, bool with_stderr = false) {
  const std::string command =
      std::string(TTC_BINARY) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer;
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe))
    out.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(Cli, AeroJsonMatchesTheLibrary) {
  const ProcessResult r =
      RunTtc("aero --alpha 12.5 --beta -3 --d_bfll 20 --d_wfl 5 --d_r -4 --json");
  ASSERT_EQ(r.exit_code, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto c = ttc::aero::BodyCoefficients(12.5, -3.0, {0, 0, 20, 0, 5, 0, -4});
  EXPECT_DOUBLE_EQ(j["CX"].get<double>(), c.cx);
  EXPECT_DOUBLE_EQ(j["CY"].get<double>(), c.cy);
  EXPECT_DOUBLE_EQ(j["CZ"].get<double>(), c.cz);
  EXPECT_DOUBLE_EQ(j["Cl"].get<double>(), c.cl);
  EXPECT_DOUBLE_EQ(j["Cm"].get<double>(), c.cm);
  EXPECT_DOUBLE_EQ(j["Cn"].get<double>(), c.cn);
}

TEST(Cli, TrimJsonMatchesTheLibrary) {
  const ProcessResult r = RunTtc("trim --alpha 15 --json");
  ASSERT_EQ(r.exit_code, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const ttc::TrimResult t = ttc::MaximumLiftPitchTrim(15.0);
  EXPECT_DOUBLE_EQ(j["touchdown_floor_mps"].get<double>(), t.touchdown_floor_mps);
  EXPECT_DOUBLE_EQ(j["CL"].get<double>(), t.cl);
  EXPECT_TRUE(j["feasible"].get<bool>());
}

// The paper's Table 1, exactly, beside this program's own counts.
TEST(Cli, SizePrintsThePaperTable1) {
  const ProcessResult standard = RunTtc("size --scheme standard --segments 48");
  ASSERT_EQ(standard.exit_code, 0);
  for (const char* n : {"2,613", "1,828", "4,776,564"}) {
    EXPECT_NE(standard.out.find(n), std::string::npos) << n << "\n" << standard.out;
  }
  const ProcessResult two = RunTtc("size --scheme two-timescale --segments 12 --ratio 4");
  ASSERT_EQ(two.exit_code, 0);
  for (const char* n : {"1,173", "1,396", "1,637,508"}) {
    EXPECT_NE(two.out.find(n), std::string::npos) << n << "\n" << two.out;
  }
}

TEST(Cli, SizeJsonAndRatioOneEqualsStandard) {
  const nlohmann::json two =
      nlohmann::json::parse(RunTtc("size --segments 12 --ratio 4 --json").out);
  EXPECT_EQ(two["paper"]["nlp_parameters"].get<int>(), 1173);
  EXPECT_EQ(two["paper"]["nlp_constraints"].get<int>(), 1396);
  EXPECT_EQ(two["paper"]["jacobian_dense_elements"].get<int64_t>(), 1637508);
  EXPECT_EQ(two["ceres"]["parameters"].get<int>(), 1173);
  const nlohmann::json standard =
      nlohmann::json::parse(RunTtc("size --scheme standard --segments 24 --json").out);
  const nlohmann::json ratio_one = nlohmann::json::parse(
      RunTtc("size --scheme two-timescale --segments 24 --ratio 1 --json").out);
  EXPECT_EQ(standard["ceres"], ratio_one["ceres"]);
  EXPECT_EQ(standard["paper"], ratio_one["paper"]);
}

TEST(Cli, SizeRejectsImpossibleGrids) {
  for (const char* args : {"size --segments 0", "size --segments -3", "size --ratio 0",
                           "size --scheme diagonal", "size --segments abc"}) {
    EXPECT_EQ(RunTtc(args).exit_code, 2) << args;
  }
}

TEST(Cli, HelpOnEverySubcommand) {
  for (const char* args :
       {"--help", "aero --help", "trim --help", "size --help", "solve --help"}) {
    const ProcessResult r = RunTtc(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args;
  }
}

TEST(Cli, BadInputExitsWithTwo) {
  for (const char* args :
       {"", "aero --alpha 5", "aero --alpha abc --beta 0", "aero --alpha nan --beta 0",
        "aero --alpha 5 --beta 0 --d_r inf", "trim", "trim --alpha nan",
        "trim --alpha 45", "frobnicate"}) {
    EXPECT_EQ(RunTtc(args).exit_code, 2) << args;
  }
}

// `ttc solve` of a tiny fixed HL-20 mesh with `options`: a usage error (exit 2) that
// says `expected`, before any solve (no solution file written).
void ExpectUsageErrorBeforeAnySolve(const std::string& options,
                                    const std::string& expected,
                                    const std::string& out_dir) {
  const ProcessResult r = RunTtc(std::string("solve ") + TTC_SOURCE_DIR +
                                     "/problems/hl20/hl20.json --fixed-mesh --segments 2 "
                                     "--ratio 2 --out " +
                                     out_dir + " " + options,
                                 true);
  EXPECT_EQ(r.exit_code, 2) << options << ": " << r.out;
  EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
  FILE* written = std::fopen((out_dir + "/solution.json").c_str(), "r");
  EXPECT_EQ(written, nullptr) << options;
  if (written) std::fclose(written);
}

// The option's name: its first word.
std::string OptionName(const std::string& option) {
  return option.substr(0, option.find(' '));
}

// The tangent predictor's options without the tangent predictor (--finish-steps: nor
// sqp).
TEST(Cli, TangentOptionsNeedTheTangentPredictor) {
  for (const char* option : {"--newton-cg 20", "--quasi-newton 5",
                             "--corrector-iterations 50", "--finish-steps 5"}) {
    ExpectUsageErrorBeforeAnySolve(option,
                                   OptionName(option) + " needs --objective-step tangent",
                                   testing::TempDir() + "cli_tangent_options");
  }
}

// IPOPT's warm-start barrier without an IPOPT warm start.
TEST(Cli, IpoptWarmMuNeedsAnIpoptWarmStart) {
  for (const char* options :
       {"--ipopt-warm-mu 1e-7", "--solver ipopt --ipopt-warm-mu 1e-7"}) {
    ExpectUsageErrorBeforeAnySolve(
        options, "--ipopt-warm-mu needs --solver ipopt and --warm-start",
        testing::TempDir() + "cli_ipopt_warm_mu");
  }
}

// Refinement options on a fixed mesh.
TEST(Cli, MeshOptionsNeedRefinement) {
  for (const char* option : {"--mesh-carried-bracket 10", "--mesh-smoothing last",
                             "--mesh-bisect-within 10", "--mesh-bisect-within 0"}) {
    ExpectUsageErrorBeforeAnySolve(option, OptionName(option) + " needs mesh refinement",
                                   testing::TempDir() + "cli_mesh_options");
  }
}

}  // namespace
