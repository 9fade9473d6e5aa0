// Whole HL-20 solves (feasibility + homotopy) per mesh, repeated; prints a Markdown
// table of medians: wall time, Ceres iterations, homotopy steps, V(tf), feasible.
//   ./build/bench/solve_bench [repetitions=5] [problem=problems/hl20/hl20.json]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "problems/hl20/hl20_problem_file.h"
#include "problems/hl20/hl20_solve.h"

namespace {

struct Row {
  std::string mesh;
  std::vector<double> wall, iterations, steps, objective;
  int feasible = 0, runs = 0;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 5;
  const std::string file = argc > 2 ? argv[2] : "problems/hl20/hl20.json";
  const ttc::hl20::Hl20Setup base = ttc::hl20::ReadHl20ProblemFile(file);
  const std::vector<ttc::Scheme> schemes = {ttc::TwoTimescaleScheme(2, 12, 4),
                                            ttc::StandardScheme(2, 48)};
  std::vector<Row> rows;
  for (const ttc::Scheme& scheme : schemes) {
    Row row{scheme.Describe(), {}, {}, {}, {}, 0, 0};
    for (int r = 0; r < repetitions; ++r) {
      ttc::hl20::Hl20Setup setup = base;
      setup.scheme = scheme;
      setup.refine_mesh = false;  // the fixed mesh, as `ttc solve --fixed-mesh`
      const auto start = std::chrono::steady_clock::now();
      const ttc::HomotopyResult result =
          ttc::hl20::SolveHl20(setup, ttc::HomotopySettings{}, nullptr).result;
      row.wall.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
              .count());
      row.iterations.push_back(result.solver_iterations);
      row.steps.push_back(static_cast<double>(result.steps.size()));
      row.objective.push_back(result.objective);
      row.feasible += result.converged && result.feasible;
      ++row.runs;
      std::fprintf(stderr, "%s run %d: %.1f s, V(tf) %.4f\n", row.mesh.c_str(), r + 1,
                   row.wall.back(), result.objective);
    }
    rows.push_back(row);
  }
  std::printf(
      "| mesh | wall s (median of %d) | Ceres iterations | homotopy steps | V(tf) m/s | "
      "converged and feasible |\n",
      repetitions);
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Row& r : rows) {
    std::printf("| %s | %.1f | %.0f | %.0f | %.4f | %d of %d |\n", r.mesh.c_str(),
                Median(r.wall), Median(r.iterations), Median(r.steps),
                Median(r.objective), r.feasible, r.runs);
  }
  return 0;
}
