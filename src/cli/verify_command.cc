// `ttc verify SOLUTION.json`: re-evaluates every defect and constraint from the file,
// propagates the equations of motion under the file's control history, checks the
// path constraints and the model's validity range (for the HL-20, TM-4302's alpha and
// beta range) between the collocation points, and estimates the local error of every
// segment of every group. Exit 0 when every check is within
// its tolerance, 3 when one is not, 2 on bad input (nothing is written then).
#include <cstdio>
#include <iostream>
#include <memory>

#include "problems/hl20/hl20_problem_file.h"
#include "src/check/multipliers.h"
#include "src/check/second_order.h"
#include "src/check/verify.h"
#include "src/cli/commands.h"
#include "src/cli/hl20_solution.h"
#include "src/solve/sqp_step.h"

namespace ttc::cli {
namespace {

struct VerifyOptions {
  std::string solution_file;
  std::string problem_file;
  bool json = false;
  VerifyTolerances tolerances;
  // --local-error-tolerance; 0: the tolerance the file was solved for (its `mesh`
  // section), else VerifyTolerances' default.
  double local_error_tolerance = 0;
  PropagationOptions propagation;
  bool second_order = false;  // the reduced Hessian's eigenvalues (dense)
};

int Run(const VerifyOptions& o) {
  Hl20Solution s;
  try {
    if (o.propagation.points_per_segment % 2 != 0)
      throw std::invalid_argument("--points must be even");
    s = LoadHl20Solution(o.solution_file, o.problem_file);
  } catch (const std::exception& e) {
    // Everything before the checks run is about the input: the file, the problem file
    // or an option.
    std::cerr << "ttc verify: " << o.solution_file << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  VerifyTolerances tolerances = o.tolerances;
  if (o.local_error_tolerance > 0) {
    tolerances.local_error = o.local_error_tolerance;
  } else if (s.data.mesh_tolerance > 0) {
    tolerances.local_error = s.data.mesh_tolerance;
  }
  const VerifyReport report =
      Verify(s.problem, *s.map, s.layout.get(), tolerances, o.propagation);
  // First-order measures (information: a solution file makes no claim of optimality,
  // so they do not decide the exit code).
  nlohmann::json optimality;
  std::string optimality_line;
  try {
    const MultiplierOptions multiplier_options = CertificateMultiplierOptions();
    TranscriptionOptions probe_options;
    probe_options.constraint_functions = true;
    Transcription probe =
        BuildTranscription(s.problem, *s.map, s.layout.get(), probe_options);
    const MultiplierEstimate m =
        EstimateMultipliers(probe, s.problem.spec(), *s.layout, multiplier_options);
    optimality = OptimalitySectionJson(m, multiplier_options);
    optimality_line = DescribeOptimality(m);
    if (o.second_order) {
      const ActiveConstraints rows =
          ActiveConstraintsAt(probe, s.problem.spec(), *s.layout, m.active_tolerance);
      std::vector<int> active;
      for (const BlockMultipliers& b : m.blocks)
        active.insert(active.end(), b.active.begin(), b.active.end());
      const ReducedCurvature c = ReducedHessianCurvature(
          rows, active, LagrangianHessian(probe, rows, m.row_lambda));
      optimality["second_order"] = {{"dimension", c.dimension},
                                    {"smallest_eigenvalue", c.smallest},
                                    {"largest_eigenvalue", c.largest},
                                    {"negative_eigenvalues", c.negative}};
      optimality_line += "\n" + DescribeCurvature(c);
    }
    if (s.data.has_optimality) {
      char b[160];
      std::snprintf(b, sizeof b,
                    " (the file says stationarity %.3e, complementarity %.3e)",
                    s.data.stationarity, s.data.complementarity);
      optimality_line += b;
    }
  } catch (const std::exception& e) {
    optimality_line = std::string("no multiplier estimates: ") + e.what();
    optimality = {{"error", e.what()}};
  }
  if (o.json) {
    nlohmann::json j = ToJson(report);
    j["optimality"] = optimality;
    j["solution"] = o.solution_file;
    j["problem"] = s.problem_source;
    j["scheme"] = s.data.scheme().Describe();
    j["final_time"] = s.data.final_time;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << o.solution_file << ": " << s.data.scheme().Describe() << ", final time "
              << s.data.final_time << " s, checked against " << s.problem_source << "\n"
              << Describe(report) << optimality_line << "\n";
  }
  return report.ok() ? kExitOk : kExitNotConverged;
}

}  // namespace

void RegisterVerifyCommand(CLI::App& app) {
  auto o = std::make_shared<VerifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Check a solution file: rebuilt defects and constraints, propagation of the "
      "equations of motion under its controls, path constraints on a dense grid");
  cmd->add_option("solution", o->solution_file, "solution file (solution.json)")
      ->required();
  cmd->add_option("--problem", o->problem_file,
                  "problem file the solution was solved with (default: "
                  "problems/hl20/hl20.json)");
  cmd->add_flag("--json", o->json, "print the report as JSON");
  cmd->add_flag("--second-order", o->second_order,
                "also the eigenvalues of the Lagrangian's Hessian on the tangent space "
                "of the active constraints (dense: small meshes)");
  cmd->add_option("--points", o->propagation.points_per_segment,
                  "dense points per finest segment (even, >= 20; default 20)")
      ->check(CLI::Range(20, 10000));
  cmd->add_option("--rtol", o->propagation.relative_tolerance,
                  "integrator relative tolerance (default 1e-10)")
      ->check(CLI::Range(1e-14, 1e-10));
  cmd->add_option("--atol", o->propagation.absolute_tolerance,
                  "integrator absolute tolerance (default 1e-10)")
      ->check(CLI::Range(1e-14, 1e-10));
  cmd->add_option("--propagation-tol", o->tolerances.propagation,
                  "largest |propagated - collocated| / state scale over the whole "
                  "horizon (default 1e-2; reported, a check only with "
                  "--gate-propagation)");
  cmd->add_flag("--gate-propagation", o->tolerances.gate_propagation,
                "fail when the whole-horizon propagation departs by more than "
                "--propagation-tol (off: an open-loop unstable vehicle amplifies any "
                "local error, docs/local-error.md)");
  cmd->add_option("--dense-path-tol", o->tolerances.dense_path,
                  "largest dense path violation / constraint scale (default 1e-2)");
  cmd->add_option("--local-error-tolerance", o->local_error_tolerance,
                  "largest local error estimate / state scale, over every segment of "
                  "every group (default: the file's mesh.tolerance, else 1e-4)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--local-error-points", o->propagation.local_error_points,
                  "comparison points per segment of the local error estimate "
                  "(default 16)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--perturbation", o->propagation.perturbation,
                  "initial perturbation of the open-loop growth report, a fraction of "
                  "each state's scale (default 1e-7)")
      ->check(CLI::Range(1e-15, 1e-1));
  cmd->add_option("--model-range-tol", o->tolerances.model_range,
                  "largest excursion outside the model's validity range, in the "
                  "quantity's units (default 0: any excursion fails)")
      ->check(CLI::NonNegativeNumber);
  cmd->final_callback([o]() {
    int code;
    try {
      code = Run(*o);
    } catch (const std::exception& e) {
      // The checks themselves could not finish (e.g. the integrator gave up): the
      // solution is not verified.
      std::cerr << "ttc verify: " << e.what() << "\n";
      code = kExitNotConverged;
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
