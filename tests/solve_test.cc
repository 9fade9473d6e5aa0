// End to end: `ttc solve` on a reduced mesh converges, and the returned point is checked
// from the solution file alone, without the solver's own report.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "problems/hl20/attitude.h"
#include "problems/hl20/dynamics.h"
#include "problems/hl20/hl20_problem.h"
#include "src/check/verify.h"
#include "src/io/solution_reader.h"
#include "src/solve/feasibility.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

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

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string DefaultProblem() {
  return std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json";
}

// A fresh, empty folder for one test's outputs.
std::string FreshDir(const std::string& name) {
  const std::string dir = std::string(TTC_TEST_OUTPUT_DIR) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `ttc ARGS...` as a child process, its stderr to `stderr_path` (no shell between, so
// that a signal reaches ttc itself).
pid_t SpawnTtc(const std::vector<std::string>& args,
               const std::string& stderr_path = "/dev/null") {
  std::vector<char*> argv = {const_cast<char*>(TTC_BINARY)};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int error =
      posix_spawn(&pid, TTC_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
}

// The child's exit code, or -signal if a signal ended it.
int WaitForExit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1000;
  if (WIFSIGNALED(status)) return -WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1000;
}

// Waits until the file at `path` has a line starting with `prefix`; returns that line.
std::string WaitForLine(const std::string& path, const std::string& prefix,
                        std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    std::istringstream lines(ReadText(path));
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind(prefix, 0) == 0 && !lines.eof()) return line;  // a whole line
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return "";
}

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct Interruption {
  int signal;
  std::vector<std::string> mesh;  // --segments and --ratio
  std::string after_line;         // progress line (prefix) after which to signal
  std::chrono::milliseconds delay;
};

// Starts a solve, signals it once it has printed `after_line` and `delay` more has
// passed, and checks what it left: complete files that hold a whole iterate.
nlohmann::json InterruptSolve(const Interruption& how, int expected_exit) {
  const std::string dir = FreshDir("interrupted_" + std::to_string(how.signal));
  const std::string out = dir + "/out", progress = dir + "/stderr.txt";
  std::vector<std::string> args = {"solve", DefaultProblem(), "--out", out};
  args.insert(args.end(), how.mesh.begin(), how.mesh.end());
  const pid_t pid = SpawnTtc(args, progress);
  EXPECT_GT(pid, 0);
  if (pid <= 0) return {};
  const std::string line =
      WaitForLine(progress, how.after_line, std::chrono::seconds(300));
  EXPECT_FALSE(line.empty()) << "no line '" << how.after_line << "' in " << progress;
  std::this_thread::sleep_for(how.delay);
  EXPECT_EQ(kill(pid, how.signal), 0);
  EXPECT_EQ(WaitForExit(pid), expected_exit) << ReadText(progress);

  // Complete files only: the JSON and the three CSVs, no temporary left behind.
  EXPECT_EQ(FilesIn(out), (std::vector<std::string>{
                              "solution.json", "solution_controls.csv",
                              "solution_rotational.csv", "solution_translational.csv"}));
  const nlohmann::json s = ReadJson(out + "/solution.json");  // throws if cut short
  EXPECT_FALSE(s["status"]["converged"].get<bool>());
  const std::string message = s["status"]["message"].get<std::string>();
  const std::string name = how.signal == SIGINT ? "SIGINT" : "SIGTERM";
  EXPECT_EQ(message.rfind("interrupted by " + name + " in step ", 0), 0u) << message;
  // A whole iterate: every node of both groups and every control point, finite.
  const auto& groups = s["scheme"]["groups"];
  for (const auto& g : groups) {
    const auto& x = s["nodes"][g["name"].get<std::string>()]["x"];
    EXPECT_EQ(x.size(), 2 * g["segments"].get<size_t>() + 1);
    for (const auto& row : x) {
      for (const auto& v : row) EXPECT_TRUE(std::isfinite(v.get<double>()));
    }
  }
  EXPECT_EQ(s["control_points"]["u"].size(), 4 * groups[0]["segments"].get<size_t>() + 1);
  return s;
}

TEST(Solve, SigintDuringTheDefaultSolveSavesTheIterateAndExits130) {
  // The header line comes just before the solver starts; 3 s later it is at work in
  // the feasibility stage of the 12/48 mesh (tens of seconds).
  InterruptSolve({SIGINT, {}, "step stage", std::chrono::seconds(3)}, 130);
}

TEST(Solve, SigtermDuringTheHomotopySavesTheLastFeasiblePointAndExits143) {
  // 3/6 is feasible after its first stage (step 0) and then takes several seconds of
  // homotopy steps: the signal lands in one of them.
  const nlohmann::json s =
      InterruptSolve({SIGTERM,
                      {"--segments", "3", "--ratio", "2", "--fixed-mesh"},
                      "   0 feasibility",
                      std::chrono::milliseconds(200)},
                     143);
  const std::string message = s["status"]["message"].get<std::string>();
  EXPECT_NE(message.find("saved the last feasible point"), std::string::npos) << message;
  EXPECT_TRUE(s["status"]["feasible"].get<bool>());  // checked at the saved point
  EXPECT_LE(s["status"]["max_scaled_defect"].get<double>(), 1e-6);
}

// A solve is a pure function of its input: the same bytes, apart from the timings, at one
// thread twice (the second to a longer output path: the heap's layout moves with it) and
// at the default two threads; with null-space smoothing steps, whose sparse QR ran on
// ATLAS's alignment-dependent kernels (src/solve/suitesparse_memory.h).
TEST(Solve, RunsAtOneAndTwoThreadsAndOtherPathsWriteIdenticalFilesApartFromTheWallTime) {
  const std::string dir = FreshDir("determinism");
  const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
      {"a", {"--threads", "1"}},
      {"b_at_an_output_path_of_another_length_than_a", {"--threads", "1"}},
      {"c", {}}};
  std::vector<std::string> texts;
  for (const auto& [run, threads] : runs) {
    const std::string out = dir + "/" + run;
    // 3/6 converges in 6 steps (feasible, infeasible and bisection steps), ~2 s.
    std::vector<std::string> args = {
        "solve",        DefaultProblem(), "--segments", "3",       "--ratio", "2",
        "--fixed-mesh", "--smooth-steps", "4",          "--quiet", "--out",   out};
    args.insert(args.end(), threads.begin(), threads.end());
    const pid_t pid = SpawnTtc(args);
    ASSERT_GT(pid, 0);
    ASSERT_EQ(WaitForExit(pid), 0);
    std::string json = ReadText(out + "/solution.json");
    const std::regex seconds("\"(wall_time_s|step_seconds|seconds)\": [^,\n]+");
    ASSERT_TRUE(std::regex_search(json, seconds));
    texts.push_back(std::regex_replace(json, seconds, "\"$1\": (masked)"));
    for (const char* csv : {"translational", "rotational", "controls"})
      texts.back() += ReadText(out + "/solution_" + std::string(csv) + ".csv");
  }
  EXPECT_GT(texts[0].size(), 1000u);
  EXPECT_TRUE(texts[0] == texts[1]) << "two runs at one thread differ";
  EXPECT_TRUE(texts[0] == texts[2]) << "one and two threads differ";
  const nlohmann::json a = ReadJson(dir + "/a/solution.json");
  EXPECT_GE(a["status"]["homotopy_steps"].get<int>(), 3);
}

TEST(Solve, ReducedMeshConvergesAndIsFeasibleFromTheFile) {
  const std::string out = std::string(TTC_TEST_OUTPUT_DIR) + "/solve_6_24";
  ASSERT_EQ(
      RunTtc(
          "solve " + std::string(TTC_SOURCE_DIR) +
          "/problems/hl20/hl20.json --segments 6 --ratio 4 --fixed-mesh --quiet --out " +
          out),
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

// The problem file with only the final heading changed to 45 deg (the boundary
// condition and the guess's end), where the optimum turns with beta at TM-4302's edge.
std::string Heading45Problem(const std::string& dir) {
  nlohmann::json j = ReadJson(DefaultProblem());
  j["final_conditions"]["psi_deg"] = 45.0;
  j["guess"]["final"]["psi_deg"] = 45.0;
  const std::string file = dir + "/hl20_heading_45.json";
  std::ofstream(file) << j.dump(1);
  return file;
}

// beta (deg) at every path point of the solution file (the finest grid's nodes and
// collocation points, where the transcription imposes its path constraints), from the
// file's numbers and the transcription's interpolants.
std::vector<double> BetaAtPathPointsDeg(const hl20::Hl20Problem& problem,
                                        const std::string& solution_file) {
  const SolutionData data = ReadSolutionFile(solution_file);
  auto layout = MakeLayout(problem.spec(), data.scheme());
  auto map = MakeCrossGridMap(*layout);
  LoadIntoLayout(data, problem.spec(), layout.get());
  const CollocatedTrajectory<hl20::Hl20Problem> trajectory(problem, *map, *layout);
  std::vector<double> beta;
  for (double tau : layout->grid(layout->num_groups() - 1).control_tau) {
    const std::vector<double> x = trajectory.State(tau * trajectory.final_time());
    beta.push_back(
        hl20::AnglesFromStates(x[hl20::kGamma], x[hl20::kPsi], &x[hl20::kE1]).beta *
        kDegPerRad);
  }
  return beta;
}

// `ttc verify` of DIR/out/solution.json: its model range check passes, every quantity
// (alpha, beta) inside TM-4302's data range at every one of its dense points.
void ExpectInsideTheAeroDatabase(const std::string& dir, const std::string& problem_file,
                                 int fine_segments) {
  const std::string report = dir + "/verify.json";
  const int code = RunTtc("verify " + dir + "/out/solution.json --problem " +
                          problem_file + " --json > " + report);
  ASSERT_TRUE(code == 0 || code == 3) << code;
  const nlohmann::json r = ReadJson(report);
  for (const auto& f : r["failed"]) EXPECT_NE(f, "model validity range") << r.dump(1);
  const nlohmann::json& ranges = r["model_range"]["per_quantity"];
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[1]["quantity"], "beta_deg");
  EXPECT_EQ(r["model_range"]["points"].get<int>(), 20 * fine_segments + 1);
  for (const auto& q : ranges) {
    EXPECT_EQ(q["largest_excursion"].get<double>(), 0.0) << q.dump();
    EXPECT_GE(q["min"].get<double>(), q["lower"].get<double>()) << q.dump();
    EXPECT_LE(q["max"].get<double>(), q["upper"].get<double>()) << q.dump();
  }
  EXPECT_GE(ranges[1]["min"].get<double>(), -10.0);
  EXPECT_LE(ranges[1]["max"].get<double>(), 10.0);
}

// On 6/24 the turn to 45 deg holds beta at its limit (issue 18: without the beta
// constraint the 12/48 optimum rode to 10.01 deg, into TM-4302's clamp): at every path
// point beta stays inside the file's [-9.9, 9.9] deg, to the solver's feasibility
// tolerance (1e-6 rad), and at every one of `ttc verify`'s dense check points inside
// TM-4302's data range [-10, 10], which verify's model range check confirms.
TEST(Solve, TurnTo45DegHoldsBetaAtTheDatabaseEdgeAtEveryPathPoint) {
  const std::string dir = FreshDir("heading_45_6_24");
  const std::string problem_file = Heading45Problem(dir);
  ASSERT_EQ(RunTtc("solve " + problem_file +
                   " --segments 6 --ratio 4 --fixed-mesh --quiet --out " + dir + "/out"),
            0);
  const std::vector<double> beta =
      BetaAtPathPointsDeg(hl20::Hl20Problem{}, dir + "/out/solution.json");
  ASSERT_EQ(beta.size(), 4u * 24 + 1);
  const double tolerance_deg = 1e-6 * kDegPerRad;
  for (size_t k = 0; k < beta.size(); ++k) {
    EXPECT_LE(std::abs(beta[k]), 9.9 + tolerance_deg) << "path point " << k;
  }
  ExpectInsideTheAeroDatabase(dir, problem_file, 24);

  // The constraint is what holds beta: the same solve with it at TM-4302's own edge,
  // [-10, 10] deg (the widest the reader accepts), leaves [-9.9, 9.9] at some path
  // point (10.0000 deg at the nodes measured, docs/aero-range.md). With [-9.9, 9.9],
  // beta ends near its limit but not on it, since the homotopy stops within its
  // bracket: 9.8984 deg with ATLAS, 9.887 on the reference BLAS, so "near" is not
  // asserted.
  nlohmann::json wide = ReadJson(problem_file);
  wide["path_constraints"]["beta_deg"]["lower"] = -10.0;
  wide["path_constraints"]["beta_deg"]["upper"] = 10.0;
  const std::string wide_file = dir + "/hl20_heading_45_beta_free.json";
  std::ofstream(wide_file) << wide.dump(1);
  ASSERT_EQ(RunTtc("solve " + wide_file +
                   " --segments 6 --ratio 4 --fixed-mesh --quiet --out " + dir + "/free"),
            0);
  const std::vector<double> free_beta =
      BetaAtPathPointsDeg(hl20::Hl20Problem{}, dir + "/free/solution.json");
  double largest = 0;
  for (double b : free_beta) largest = std::max(largest, std::abs(b));
  EXPECT_GT(largest, 9.9);
}

// Refinement from the problem file's mesh section, with a budget of two passes that a
// tolerance of 1e-3 cannot be met in from 2/8: the file records both passes, says the
// mesh did not converge, the exit is 3, and verify holds the file to its tolerance. The
// refined file warm-starts a fixed-mesh solve on its own unequal segments.
TEST(Solve, MeshRefinementRecordsItsPassesAndSaysWhenItStoppedShort) {
  const std::string dir = FreshDir("refine_2_8");
  nlohmann::json j = ReadJson(DefaultProblem());
  j["mesh"] = {{"tolerance", 1e-3}, {"max_passes", 2}, {"max_segments", 1000}};
  const std::string problem = dir + "/refine.json";
  std::ofstream(problem) << j.dump(1);
  EXPECT_EQ(RunTtc("solve " + problem + " --segments 2 --ratio 4 --quiet --out " + dir +
                   "/out"),
            3);
  const nlohmann::json file = ReadJson(dir + "/out/solution.json");
  ASSERT_TRUE(file.contains("mesh")) << file.dump(1).substr(0, 500);
  EXPECT_EQ(file["mesh"]["tolerance"].get<double>(), 1e-3);
  EXPECT_FALSE(file["mesh"]["converged"].get<bool>());
  ASSERT_EQ(file["mesh"]["passes"].size(), 2u);
  EXPECT_EQ(file["mesh"]["passes"][0]["segments"], nlohmann::json({2, 8}));
  EXPECT_GT(file["mesh"]["max_local_error"].get<double>(), 1e-3);
  EXPECT_NE(file["status"]["message"].get<std::string>().find("budget of 2 passes"),
            std::string::npos);
  ASSERT_TRUE(file.contains("accuracy"));
  EXPECT_EQ(file["accuracy"]["max_scaled"], file["mesh"]["max_local_error"]);
  // verify: the local error is judged against the file's 1e-3 ...
  EXPECT_EQ(RunTtc("verify " + dir + "/out/solution.json --problem " + problem +
                   " --json > " + dir + "/verify.json"),
            3);
  const nlohmann::json report = ReadJson(dir + "/verify.json");
  EXPECT_EQ(report["tolerances"]["max_scaled_local_error"].get<double>(), 1e-3);
  // ... and the command line's tolerance wins over it.
  EXPECT_EQ(RunTtc("verify " + dir + "/out/solution.json --problem " + problem +
                   " --local-error-tolerance 100 --json > " + dir + "/verify100.json"),
            3);
  EXPECT_EQ(ReadJson(dir + "/verify100.json")["tolerances"]["max_scaled_local_error"]
                .get<double>(),
            100.0);
  // The refined mesh warm-starts a fixed-mesh solve of the same segments.
  EXPECT_EQ(
      RunTtc("solve " + problem + " --fixed-mesh --max-steps 1 --quiet --warm-start " +
             dir + "/out/solution.json --out " + dir + "/again"),
      3);  // one step: not bracketed
  const nlohmann::json again = ReadJson(dir + "/again/solution.json");
  EXPECT_FALSE(again.contains("mesh"));
  EXPECT_EQ(again["scheme"]["groups"][1]["segments"],
            file["scheme"]["groups"][1]["segments"]);
  EXPECT_EQ(again["nodes"]["rotational"]["t"].size(),
            file["nodes"]["rotational"]["t"].size());
  // Naming the file's own scheme keeps its unequal segments too (it used to be read as
  // "the equal-segment scheme of that name" and refused).
  EXPECT_EQ(RunTtc("solve " + problem +
                   " --scheme two-timescale --fixed-mesh --max-steps 1 --quiet "
                   "--warm-start " +
                   dir + "/out/solution.json --out " + dir + "/named"),
            3);
  EXPECT_EQ(ReadJson(dir + "/named/solution.json")["nodes"]["rotational"]["t"].size(),
            file["nodes"]["rotational"]["t"].size());
}

// A refined HL-20 variant (final heading 30 deg, bench/family_bench.py, 63/225) whose
// every segment is within the local-error tolerance, but whose gamma_rate leaves its
// bound between the points of the last segment (1.06e-2 of its scale, verify's dense
// path tolerance 1e-2): verify rejects it; refinement from it bisects where the path is
// worst (MeshRefinementSettings::dense_path_tolerance), and verify passes the result.
TEST(Solve, RefinementSplitsWhereThePathIsViolatedBetweenThePoints) {
  const std::string dir = FreshDir("dense_path");
  const std::string data =
      std::string(TTC_SOURCE_DIR) + "/tests/data/hl20_psif30_refined";
  EXPECT_EQ(RunTtc("verify " + data + "/solution.json --problem " + data +
                   "/problem.json > " + dir + "/before.txt"),
            3);
  std::ifstream before_text(dir + "/before.txt");
  const std::string before((std::istreambuf_iterator<char>(before_text)), {});
  EXPECT_NE(before.find("NOT within tolerances: dense path constraints"),
            std::string::npos)
      << before;
  ASSERT_EQ(
      RunTtc("solve " + data + "/problem.json --warm-start " + data +
             "/solution.json --mesh-tolerance 1e-4 --smooth-steps 0 --quiet --out " +
             dir + "/out"),
      0);
  const nlohmann::json file = ReadJson(dir + "/out/solution.json");
  const nlohmann::json& passes = file["mesh"]["passes"];
  ASSERT_GE(passes.size(), 2u);
  // The first pass is the file's own mesh, within the local error: only the dense path
  // asked for the next.
  EXPECT_LE(passes[0]["max_local_error"].get<double>(), 1e-4);
  EXPECT_GT(passes[1]["segments"][1].get<int>(), passes[0]["segments"][1].get<int>());
  EXPECT_EQ(RunTtc("verify " + dir + "/out/solution.json --problem " + data +
                   "/problem.json > " + dir + "/after.txt"),
            0);
}

TEST(Solve, ContradictoryMeshOptionsExitWithTwo) {
  const std::string dir = FreshDir("mesh_options");
  EXPECT_EQ(RunTtc("solve " + DefaultProblem() + " --fixed-mesh --mesh-tolerance 1e-4 " +
                   "--quiet --out " + dir + "/out 2> " + dir + "/err"),
            2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
  EXPECT_EQ(
      RunTtc("solve " + DefaultProblem() + " --solver ipopt --mesh-tolerance 1e-4 " +
             "--quiet --out " + dir + "/out 2> " + dir + "/err"),
      2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

TEST(Solve, BadModelContinuationOptionsExitWithTwoAndNameTheOption) {
  const std::string dir = FreshDir("abs_continuation");
  // Each with the reason the problem file's reader gives (AbsContinuationStepError).
  const std::pair<std::string, std::string> cases[] = {
      {"1,2", "must be below the one before"},
      {"0", "must be in (0, 10] deg"},
      {"11", "must be in (0, 10] deg"},
      {"1,x", "must be a number"},
      {"1,,0.5", "must be a number"}};
  for (const auto& [bad, reason] : cases) {
    EXPECT_EQ(RunTtc("solve " + DefaultProblem() + " --fixed-mesh --abs-continuation " +
                     bad + " --quiet --out " + dir + "/out 2> " + dir + "/err"),
              2)
        << bad;
    const std::string err = ReadText(dir + "/err");
    EXPECT_NE(err.find("--abs-continuation"), std::string::npos) << bad;
    EXPECT_NE(err.find(reason), std::string::npos) << bad << ": " << err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << bad;
  }
  EXPECT_EQ(RunTtc("solve " + DefaultProblem() +
                   " --fixed-mesh --solver ipopt --abs-continuation 1 --quiet --out " +
                   dir + "/out 2> " + dir + "/err"),
            2);
  EXPECT_NE(ReadText(dir + "/err").find("not of ipopt"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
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
      {"beta_beyond_the_database",
       [](nlohmann::json& j) { j["path_constraints"]["beta_deg"]["upper"] = 15.0; }},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    c.mutate(j);
    const std::string file = dir + "/" + c.name + ".json";
    std::ofstream(file) << j.dump();
    const std::string out = dir + "/out_" + c.name;
    EXPECT_EQ(RunTtc("solve " + file + " --quiet --out " + out + " 2>/dev/null"), 2)
        << c.name;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name << " created " << out;
  }
  // Text that no JSON value holds: a number beyond a double, a duplicate key.
  std::string text = good.dump();
  const std::string h_upper = "\"upper\":10000.0";
  ASSERT_NE(text.find(h_upper), std::string::npos);
  for (const auto& [name, replacement] :
       {std::pair{"infinite", "\"upper\":1e999"},
        std::pair{"duplicate", "\"upper\":10000.0,\"upper\":5.0"}}) {
    const std::string file = dir + "/" + name + ".json";
    std::ofstream(file) << std::string(text).replace(text.find(h_upper), h_upper.size(),
                                                     replacement);
    // An existing output folder is left as it was.
    const std::string out = dir + "/out_" + name;
    std::filesystem::create_directories(out);
    std::ofstream(out + "/solution.json") << "previous";
    EXPECT_EQ(RunTtc("solve " + file + " --quiet --out " + out + " 2>/dev/null"), 2)
        << name;
    EXPECT_EQ(ReadText(out + "/solution.json"), "previous") << name;
    EXPECT_EQ(FilesIn(out).size(), 1u) << name;
  }
  std::ofstream(dir + "/not_json.json") << "{ this is not json";
  EXPECT_EQ(
      RunTtc("solve " + dir + "/not_json.json --quiet --out " + dir + "/o 2>/dev/null"),
      2);
  EXPECT_EQ(
      RunTtc("solve " + dir + "/missing.json --quiet --out " + dir + "/o 2>/dev/null"),
      2);
}

// A warm start from a solution file written by hand (same numbers, another layout of
// the text) for both solvers: the homotopy needs fewer iterations than from the guess.
TEST(Solve, WarmStartFromAHandWrittenSolutionFileForEitherSolver) {
  const std::string dir = FreshDir("warm_start");
  ASSERT_EQ(RunTtc("solve " + DefaultProblem() +
                   " --segments 3 --ratio 2 --fixed-mesh --quiet --out " + dir + "/cold"),
            0);
  const nlohmann::json cold = ReadJson(dir + "/cold/solution.json");
  const std::string hand = dir + "/by_hand.json";
  std::ofstream(hand) << cold.dump(1, '\t');  // another text, the same document

  ASSERT_EQ(RunTtc("solve " + DefaultProblem() + " --fixed-mesh --warm-start " + hand +
                   " --quiet --out " + dir + "/warm"),
            0);
  const nlohmann::json warm = ReadJson(dir + "/warm/solution.json");
  EXPECT_EQ(warm["scheme"], cold["scheme"]);  // the file's scheme, none given
  EXPECT_TRUE(warm["status"]["feasible"].get<bool>());
  EXPECT_LT(warm["status"]["solver_iterations"].get<int>(),
            cold["status"]["solver_iterations"].get<int>());
  EXPECT_NEAR(warm["objective"]["value"].get<double>(),
              cold["objective"]["value"].get<double>(), 0.1);  // the bracket

  const int exit_code =
      RunTtc("solve " + DefaultProblem() + " --solver ipopt --fixed-mesh --warm-start " +
             hand + " --ipopt-max-iterations 20 --quiet --out " + dir + "/ipopt");
  EXPECT_TRUE(exit_code == 0 || exit_code == 3) << exit_code;
  const nlohmann::json ipopt = ReadJson(dir + "/ipopt/solution.json");
  const std::string message = ipopt["status"]["message"].get<std::string>();
  EXPECT_EQ(message.rfind("IPOPT ", 0), 0u) << message;
  EXPECT_NE(message.find("warm from " + hand), std::string::npos) << message;
  // The multipliers start from the estimate at the file's point unless told otherwise.
  EXPECT_NE(message.find("multipliers from the least-squares estimate"),
            std::string::npos)
      << message;
  EXPECT_LE(ipopt["status"]["solver_iterations"].get<int>(), 20);
  EXPECT_EQ(ipopt["scheme"], cold["scheme"]);
}

// A file of another mesh is carried onto the mesh asked for by its own interpolants
// (mesh continuation; the values in tests/hl20_solve_test.cc): the 3/6 point starts a
// 6/12 solve, for either solver.
TEST(Solve, WarmStartFromAnotherMeshIsCarriedOntoIt) {
  const std::string dir = FreshDir("warm_start_other_mesh");
  const std::string solve = "solve " + DefaultProblem() + " --fixed-mesh --quiet ";
  const int coarse =
      RunTtc(solve + "--max-steps 1 --segments 3 --ratio 2 --out " + dir + "/coarse");
  ASSERT_TRUE(coarse == 0 || coarse == 3) << coarse;
  const std::string from = " --warm-start " + dir + "/coarse/solution.json";
  const int carried = RunTtc(solve + "--max-steps 1 --segments 6 --ratio 2" + from +
                             " --out " + dir + "/carried");
  ASSERT_TRUE(carried == 0 || carried == 3) << carried;
  const nlohmann::json c = ReadJson(dir + "/carried/solution.json");
  EXPECT_EQ(c["scheme"]["groups"][0]["segments"].get<int>(), 6);
  EXPECT_EQ(c["scheme"]["groups"][1]["segments"].get<int>(), 12);
  EXPECT_TRUE(c["status"]["feasible"].get<bool>());
  const int ipopt =
      RunTtc(solve + "--solver ipopt --ipopt-max-iterations 5 --segments 6 --ratio 2" +
             from + " --out " + dir + "/ipopt");
  EXPECT_TRUE(ipopt == 0 || ipopt == 3) << ipopt;
  EXPECT_EQ(ReadJson(dir + "/ipopt/solution.json")["scheme"], c["scheme"]);
}

TEST(Solve, BadWarmStartFilesExitWithTwoNameTheFieldAndWriteNothing) {
  const std::string dir = FreshDir("bad_warm_start");
  RunTtc("solve " + DefaultProblem() +
         " --segments 3 --ratio 2 --fixed-mesh --max-steps 1 --quiet --out " + dir +
         "/start");
  nlohmann::json good = ReadJson(dir + "/start/solution.json");
  nlohmann::json bad = good;
  bad["nodes"]["rotational"]["x"][0][2] = "fast";
  std::ofstream(dir + "/bad_field.json") << bad.dump();
  struct Case {
    std::string name, args, expected;
  };
  const std::vector<Case> cases = {
      {"missing", "--warm-start " + dir + "/none.json", "none.json"},
      {"bad_field", "--warm-start " + dir + "/bad_field.json",
       "nodes.rotational.x[0][2]"},
  };
  for (const Case& c : cases) {
    const std::string out = dir + "/out_" + c.name, err = dir + "/" + c.name + ".err";
    EXPECT_EQ(RunTtc("solve " + DefaultProblem() + " " + c.args + " --quiet --out " +
                     out + " 2>" + err),
              2)
        << c.name;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name << " created " << out;
    const std::string text = ReadText(err);
    EXPECT_NE(text.find("--warm-start"), std::string::npos) << c.name << ": " << text;
    EXPECT_NE(text.find(c.expected), std::string::npos) << c.name << ": " << text;
  }
}

}  // namespace
}  // namespace ttc
