// The race (issue 6): for each mesh, our homotopy from the documented guess, IPOPT cold
// from the same guess, and IPOPT warm-started from our result, each run as the user runs
// it (`ttc solve ...` in a child process, one thread), repeated; medians of wall time,
// iterations and V(tf), how many runs were feasible, IPOPT's status, the child's peak
// resident memory (wait4's ru_maxrss) and the Jacobian's structural nonzeros.
//
//   ./build/bench/race_bench [--runs 3] [--meshes 12/48,std48,...] [--time-limit 1800]
//                            [--ipopt-time-limit 900] [--solvers ours,ipopt-cold,...]
//                            [--csv race.csv] [--markdown race.md] [--work DIR]
//                            [--ipopt-hessian limited-memory|exact] [--ours-options "..."]
//   ./build/bench/race_bench --tabulate a.csv b.csv [--markdown race.md]
//
// Meshes: std48 (standard 48), 12/48 (the paper's), the ladder 24/96, 48/192, 96/384,
// and ratios 1, 2, 4, 8 at 48 fine segments: 48/48, 24/48, 12/48, 6/48. Below the table:
// the exponent p of wall ~ (fine segments)^p along the ratio-4 ladder, per solver, fitted
// by least squares in log-log over the meshes whose every run finished on its own.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Mesh {
  std::string name;  // as in the table
  std::vector<std::string> args;
  int fine_segments = 0;
  int ratio = 1;
};

Mesh MeshFromName(const std::string& name) {
  if (name.rfind("std", 0) == 0) {
    const std::string n = name.substr(3);
    return {"standard " + n, {"--scheme", "standard", "--segments", n}, std::stoi(n), 1};
  }
  const size_t slash = name.find('/');
  if (slash == std::string::npos) throw CLI::ValidationError("mesh " + name);
  const int coarse = std::stoi(name.substr(0, slash)),
            fine = std::stoi(name.substr(slash + 1));
  if (coarse <= 0 || fine % coarse != 0) throw CLI::ValidationError("mesh " + name);
  return {"two-timescale " + name,
          {"--scheme", "two-timescale", "--segments", std::to_string(coarse), "--ratio",
           std::to_string(fine / coarse)},
          fine,
          fine / coarse};
}

struct Run {
  std::string mesh, solver;
  int run = 0;
  double wall_s = 0;
  int exit_code = 0;
  int iterations = 0;
  double objective = 0;
  bool feasible = false, converged = false;
  std::string status;
  double peak_rss_mb = 0;
  long jacobian_nonzeros = 0;
  bool two_timescale = false;
  int fine_segments = 0, ratio = 1;
};

// "a b  c" -> {"a", "b", "c"}.
std::vector<std::string> SplitWords(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// Least-squares slope of log(y) against log(x); NaN with fewer than two distinct x.
double LogLogSlope(const std::vector<std::pair<double, double>>& xy) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(xy.size());
  for (const auto& [x, y] : xy) {
    sx += std::log(x);
    sy += std::log(y);
    sxx += std::log(x) * std::log(x);
    sxy += std::log(x) * std::log(y);
  }
  const double d = n * sxx - sx * sx;
  return xy.size() < 2 || d <= 1e-12 ? std::nan("") : (n * sxy - sx * sy) / d;
}

// Runs `ttc solve` with `args` in a child; fills wall time, exit code and peak memory.
void RunChild(const std::vector<std::string>& args, Run* r) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(TTC_BINARY));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    // Progress lines and IPOPT's output would drown the table.
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execv(TTC_BINARY, argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r->wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r->peak_rss_mb = usage.ru_maxrss / 1024.0;  // kB on Linux
}

bool ReadSolution(const std::string& file, Run* r) {
  std::ifstream in(file);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return false;
  const auto& s = j.at("status");
  r->iterations = s.at("solver_iterations").get<int>();
  r->feasible = s.at("feasible").get<bool>();
  r->converged = s.at("converged").get<bool>();
  r->objective = j.at("objective").at("value").get<double>();
  r->jacobian_nonzeros = j.at("size").at("jacobian_structural_nonzeros").get<long>();
  r->status = s.at("message").get<std::string>();
  return true;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// IPOPT's status word from the solution message ("IPOPT Solve_Succeeded after ...").
std::string ShortStatus(const Run& r) {
  if (r.solver == "ours") {
    if (r.status.rfind("stopped at the time limit", 0) == 0) return "time limit";
    if (!r.converged) return "not converged";
    // The SQP steps stop on the first-order certificate, the bisection on its bracket.
    return r.status.rfind("V(T) stationary", 0) == 0 ? "stationary" : "bracketed";
  }
  const size_t at = r.status.find("IPOPT ");
  if (at == std::string::npos) return "exit " + std::to_string(r.exit_code);
  std::string word = r.status.substr(at + 6);
  word = word.substr(0, word.find(' '));
  if (r.status.find("time limit") != std::string::npos) word += " (time limit)";
  return word;
}

// The fields of one line written by Csv() and the plain numbers between them.
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// Runs of an earlier race CSV (--tabulate), as they were written below.
std::vector<Run> ReadRuns(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Run> runs;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() != 12) throw std::runtime_error(file + ": a line without 12 fields");
    Run r;
    r.mesh = f[0];
    r.solver = f[1];
    r.run = std::stoi(f[2]);
    r.wall_s = std::stod(f[3]);
    r.exit_code = std::stoi(f[4]);
    r.iterations = std::stoi(f[5]);
    r.objective = std::stod(f[6]);
    r.feasible = f[7] == "1";
    r.converged = f[8] == "1";
    r.peak_rss_mb = std::stod(f[9]);
    r.jacobian_nonzeros = std::stol(f[10]);
    r.status = f[11];
    const std::string name = r.mesh.substr(r.mesh.find(' ') + 1);
    const Mesh mesh =
        MeshFromName(r.mesh.rfind("standard", 0) == 0 ? "std" + name : name);
    r.two_timescale = r.mesh.rfind("two-timescale", 0) == 0;
    r.fine_segments = mesh.fine_segments;
    r.ratio = mesh.ratio;
    runs.push_back(r);
  }
  return runs;
}

std::string Csv(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Race: our homotopy against IPOPT cold and IPOPT warm-started from it"};
  int runs = 3;
  std::vector<std::string> meshes = {"12/48",  "std48", "24/96", "48/192",
                                     "96/384", "48/48", "24/48", "6/48"};
  double time_limit = 1800, ipopt_time_limit = 900;
  std::string csv_file = "race.csv", markdown_file = "race.md", work = "race_work";
  std::string problem = TTC_SOURCE_DIR "/problems/hl20/hl20.json";
  std::vector<std::string> only = {"ours", "ipopt cold", "ipopt warm"};
  std::string ipopt_hessian = "limited-memory";
  std::string ours_options;
  app.add_option("--runs", runs, "runs per mesh and solver (median)")
      ->check(CLI::Range(1, 100));
  app.add_option("--meshes", meshes, "meshes: std48, 12/48, 24/96, ...")->delimiter(',');
  app.add_option("--ipopt-time-limit", ipopt_time_limit,
                 "wall seconds per IPOPT solve (besides its 3000 iterations)");
  app.add_option("--time-limit", time_limit,
                 "wall seconds per solve (ttc solve --time-limit)");
  app.add_option("--csv", csv_file, "every run, one row each");
  app.add_option("--markdown", markdown_file, "the table of medians");
  app.add_option("--work", work, "folder for the solution files of the runs");
  app.add_option("--problem", problem, "problem file");
  app.add_option("--solvers", only, "a subset of: ours, ipopt-cold, ipopt-warm")
      ->delimiter(',')
      ->transform([](std::string s) {
        std::replace(s.begin(), s.end(), '-', ' ');
        return s;
      });
  app.add_option("--ipopt-hessian", ipopt_hessian, "passed to ttc solve")
      ->check(CLI::IsMember({"limited-memory", "exact"}));
  app.add_option("--ours-options", ours_options,
                 "more ttc solve options for ours, space-separated (for instance "
                 "\"--objective-step sqp\"); IPOPT warm starts from the file they give");
  std::vector<std::string> tabulate;
  app.add_option("--tabulate", tabulate,
                 "run nothing: the table (and exponents) of the runs in these CSV files "
                 "of earlier races, e.g. of meshes raced separately");
  CLI11_PARSE(app, argc, argv);
  std::vector<Run> all;
  if (!tabulate.empty()) {
    for (const std::string& file : tabulate) {
      const std::vector<Run> runs = ReadRuns(file);
      all.insert(all.end(), runs.begin(), runs.end());
    }
    meshes.clear();  // skip the races below
    csv_file = "/dev/null";
  }
  mkdir(work.c_str(), 0755);

  std::ofstream csv(csv_file);
  csv << "mesh,solver,run,wall_s,exit_code,iterations,objective,feasible,converged,"
         "peak_rss_mb,jacobian_nonzeros,status\n";
  for (const std::string& name : meshes) {
    const Mesh mesh = MeshFromName(name);
    std::string dir_name = name;
    std::replace(dir_name.begin(), dir_name.end(), '/', '_');
    for (int k = 0; k < runs; ++k) {
      const std::string base = work + "/" + dir_name + "_run" + std::to_string(k);
      const std::string ours_dir = base + "_ours";
      struct Solver {
        std::string name, dir;
        std::vector<std::string> extra;
      };
      const std::vector<Solver> solvers = {
          {"ours", ours_dir, SplitWords(ours_options)},
          {"ipopt cold",
           base + "_ipopt_cold",
           {"--solver", "ipopt", "--ipopt-hessian", ipopt_hessian}},
          {"ipopt warm",
           base + "_ipopt_warm",
           {"--solver", "ipopt", "--ipopt-hessian", ipopt_hessian, "--warm-start",
            ours_dir + "/solution.json"}},
      };
      for (const Solver& s : solvers) {
        if (std::find(only.begin(), only.end(), s.name) == only.end()) continue;
        std::vector<std::string> args = {
            "solve",
            problem,
            "--quiet",
            "--out",
            s.dir,
            "--time-limit",
            std::to_string(s.name == "ours" ? time_limit : ipopt_time_limit),
            "--fixed-mesh"};  // the race is on the mesh given, for both solvers
        args.insert(args.end(), mesh.args.begin(), mesh.args.end());
        args.insert(args.end(), s.extra.begin(), s.extra.end());
        Run r;
        r.mesh = mesh.name;
        r.solver = s.name;
        r.run = k;
        r.two_timescale = mesh.name.rfind("two-timescale", 0) == 0;
        r.fine_segments = mesh.fine_segments;
        r.ratio = mesh.ratio;
        RunChild(args, &r);
        if (!ReadSolution(s.dir + "/solution.json", &r)) r.status = "no solution file";
        std::fprintf(stderr, "%-22s %-11s run %d: %8.1f s %6d its V(tf) %.4f %s %s\n",
                     r.mesh.c_str(), r.solver.c_str(), k, r.wall_s, r.iterations,
                     r.objective, r.feasible ? "feasible" : "NOT feasible",
                     ShortStatus(r).c_str());
        csv << Csv(r.mesh) << "," << Csv(r.solver) << "," << r.run << "," << r.wall_s
            << "," << r.exit_code << "," << r.iterations << "," << r.objective << ","
            << r.feasible << "," << r.converged << "," << r.peak_rss_mb << ","
            << r.jacobian_nonzeros << "," << Csv(r.status) << "\n";
        csv.flush();
        all.push_back(r);
      }
    }
  }

  // Medians per (mesh, solver), in the order run.
  std::ostringstream md;
  md << "| mesh | solver | wall s | iterations | V(tf) m/s | feasible | status | peak MB "
        "| Jacobian nonzeros |\n| --- | --- | ---: | ---: | ---: | ---: | --- | ---: | "
        "---: |\n";
  std::vector<std::pair<std::string, std::string>> keys;
  for (const Run& r : all) {
    if (std::find(keys.begin(), keys.end(), std::make_pair(r.mesh, r.solver)) ==
        keys.end())
      keys.emplace_back(r.mesh, r.solver);
  }
  for (const auto& [mesh, solver] : keys) {
    std::vector<double> wall, its, objective, rss;
    int feasible = 0, n = 0;
    long nonzeros = 0;
    std::map<std::string, int> statuses;
    for (const Run& r : all) {
      if (r.mesh != mesh || r.solver != solver) continue;
      ++n;
      wall.push_back(r.wall_s);
      its.push_back(r.iterations);
      objective.push_back(r.objective);
      rss.push_back(r.peak_rss_mb);
      feasible += r.feasible;
      nonzeros = r.jacobian_nonzeros;
      ++statuses[ShortStatus(r)];
    }
    std::string status;
    for (const auto& [word, count] : statuses) {
      if (!status.empty()) status += ", ";
      status += word + (count == n ? "" : " (" + std::to_string(count) + ")");
    }
    char line[400];
    std::snprintf(line, sizeof line,
                  "| %s | %s | %.1f | %.0f | %.4f | %d of %d | %s | %.0f | %ld |\n",
                  mesh.c_str(), solver.c_str(), Median(wall), Median(its),
                  Median(objective), feasible, n, status.c_str(), Median(rss), nonzeros);
    md << line;
  }

  // Cost against mesh size along the ratio-4 ladder (12/48, 24/96, 48/192, ...): the
  // wall time to a converged, feasible solution (meshes where every run ended so), and
  // the wall time per iteration (every ladder mesh; meaningful for runs that hit a
  // limit).
  md << "\n";
  for (const std::string& solver : {"ours", "ipopt cold", "ipopt warm"}) {
    std::vector<std::pair<double, double>> solved, per_iteration;
    std::string solved_meshes, all_meshes;
    for (const auto& [mesh, s] : keys) {
      if (s != solver) continue;
      std::vector<double> wall, wall_per_iteration;
      bool on_ladder = false, all_solved = true;
      int fine = 0;
      for (const Run& r : all) {
        if (r.mesh != mesh || r.solver != solver) continue;
        on_ladder = r.two_timescale && r.ratio == 4;
        fine = r.fine_segments;
        all_solved = all_solved && r.converged && r.feasible;
        wall.push_back(r.wall_s);
        wall_per_iteration.push_back(r.wall_s / std::max(1, r.iterations));
      }
      if (!on_ladder) continue;
      const std::string name = std::to_string(fine / 4) + "/" + std::to_string(fine);
      per_iteration.emplace_back(fine, Median(wall_per_iteration));
      all_meshes += (all_meshes.empty() ? "" : ", ") + name;
      if (!all_solved) continue;
      solved.emplace_back(fine, Median(wall));
      solved_meshes += (solved_meshes.empty() ? "" : ", ") + name;
    }
    char line[400];
    if (solved.size() >= 2) {
      std::snprintf(line, sizeof line,
                    "- %s: median wall time to a converged, feasible solution ~ (fine "
                    "segments)^%.2f over %s (least squares in log-log)\n",
                    solver.c_str(), LogLogSlope(solved), solved_meshes.c_str());
    } else {
      std::snprintf(line, sizeof line,
                    "- %s: fewer than two ratio-4 meshes where every run converged "
                    "feasible; no exponent of the wall time to a solution\n",
                    solver.c_str());
    }
    md << line;
    if (per_iteration.size() >= 2) {
      std::snprintf(line, sizeof line,
                    "- %s: median wall time per iteration ~ (fine segments)^%.2f over "
                    "%s\n",
                    solver.c_str(), LogLogSlope(per_iteration), all_meshes.c_str());
      md << line;
    }
  }
  std::ofstream(markdown_file) << md.str();
  std::printf("%s", md.str().c_str());
  std::fprintf(stderr, "wrote %s and %s\n", csv_file.c_str(), markdown_file.c_str());
  return 0;
}
