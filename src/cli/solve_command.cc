// `ttc solve PROBLEM.json`: feasibility, then the homotopy toward the minimum touchdown
// velocity; writes the solution file and its CSVs; exit 0 only when converged and
// feasible (checked at the returned point), 3 otherwise, 2 on bad input (nothing
// written), 128 + N on signal N (SIGINT, SIGTERM: the point reached is written first).
#include <glog/logging.h>
#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "problems/hl20/hl20_problem_file.h"
#include "problems/hl20/hl20_solve.h"
#include "src/check/jacobian_structure.h"
#include "src/check/multipliers.h"
#include "src/cli/commands.h"
#include "src/io/solution_file.h"
#include "src/io/solution_reader.h"
#include "src/solve/interrupt.h"

namespace ttc::cli {
namespace {

static_assert(ExitCodeForSignal(SIGINT) == kExitSigint &&
              ExitCodeForSignal(SIGTERM) == kExitSigterm);

struct SolveOptions {
  std::string problem_file;
  std::string scheme;  // empty: the file's
  int segments = 0;    // 0: the file's
  int ratio = 0;
  std::string out_dir = "out";
  bool quiet = false;
  bool ceres_reports = false;
  int max_steps = 0;  // 0: the homotopy's own limit
  // Evaluation threads: the output is the same byte for byte at any count (the blocks
  // are evaluated ahead of Ceres' one-thread loop, and SuiteSparse's memory is aligned:
  // docs/determinism.md); 2 is this 2-core project machine's fastest.
  int threads = 2;
  std::string solver = "ceres";  // ceres (the homotopy) or ipopt
  std::string warm_start;        // a solution file to start from, "" for the guess
  int ipopt_print_level = 0;
  int ipopt_max_iterations = 3000;               // IPOPT's own default
  std::string ipopt_hessian = "limited-memory";  // or exact
  bool ipopt_primal_only = false;  // a warm start without the multiplier estimate
  double ipopt_warm_mu = 0;        // 0: WarmStartBarrier's rule
  double time_limit = 0;           // s, 0: none
  double mesh_tolerance = 0;       // > 0: refine to it (overrides the file)
  double mesh_max_lambda_h = 0;    // > 0: a-priori mesh size (docs/stiffness.md)
  std::string mesh_smoothing;      // "", or last / first / every (MeshSmoothing)
  double mesh_carried_bracket = -1;  // < 0: the library's carried_bracket_within
  double mesh_bisect_within = -1;    // < 0: the problem file's mesh.bisect_within
  bool fixed_mesh = false;         // solve exactly the mesh given
  bool first_mesh_on_easier_model = false;  // MeshRefinementSettings' flag
  std::string abs_continuation;  // "", "none" or "8,4,2,1": overrides the file's list
  std::string objective_step = "bisection";  // or "al", "tangent" (HomotopySettings)
  int quasi_newton_memory = 0;               // TangentStepSettings::quasi_newton_memory
  int newton_cg = 0;                         // TangentStepSettings::newton_cg_iterations
  int corrector_iterations = 0;              // TangentStepSettings::corrector_iterations
  int finish_steps = 0;                      // TangentStepSettings::finish_steps
  double smooth = -1;  // smoothing stage weight, 0: none, < 0: kDefaultSmoothingWeight
  // Null-space smoothing steps (HomotopySettings), 0: none; -1: the problem file's
  // mesh.smooth_steps when the mesh is refined, else none.
  int smooth_steps = -1;
  std::vector<std::string> smooth_only;  // its quantities; empty: every state and control
  double smooth_damping = 0;             // its first damping mu, 0: the library's
  int smooth_polish_iterations = 0;      // each polish's limit, 0: the library's
};

// The smoothing stage's weight when --smooth is not given (docs/smoothing.md).
constexpr double kDefaultSmoothingWeight = 0;

// --objective-step sqp's step limit when --finish-steps is not given: HL-20 smoothed
// 6/24 from the guess was certified after 118 tries; 12/48 was still falling, not
// certified, after 300 (docs/objective-step.md).
constexpr int kDefaultSqpSteps = 300;

// The scheme to solve: the problem file's (or the warm start's), with the command
// line's overrides.
Scheme ChooseScheme(const SolveOptions& o, const Scheme& from_file) {
  // A refined mesh (a warm start's) is kept as it is unless the command line names
  // another (naming its own scheme keeps it).
  if (from_file.refined() && o.segments == 0 && o.ratio == 0 &&
      (o.scheme.empty() || o.scheme == from_file.name))
    return from_file;
  const int segments = o.segments > 0 ? o.segments : from_file.segments.front();
  const std::string name = o.scheme.empty() ? from_file.name : o.scheme;
  const int ratio =
      o.ratio > 0 ? o.ratio : from_file.segments.back() / from_file.segments.front();
  if (name == "standard") return StandardScheme(2, segments);
  if (static_cast<int64_t>(segments) * ratio > hl20::kMaxSegments) {
    throw std::invalid_argument("--segments " + std::to_string(segments) + " --ratio " +
                                std::to_string(ratio) +
                                ": the finest grid would have more than " +
                                std::to_string(hl20::kMaxSegments) + " segments");
  }
  return TwoTimescaleScheme(2, segments, ratio);
}

// The pass line's account of its null-space smoothing: steps accepted, S and the total
// variation of the body rates (or of the first states) before and after.
// 0.25 -> "1/4" (the fractions of a refinement's retries are powers of 1/2).
std::string FractionText(double fraction) {
  return "1/" + std::to_string(static_cast<long>(std::lround(1 / fraction)));
}

std::string SmoothingText(const MeshPass& p) {
  if (!p.smoothed) return "";
  const NullSpaceSmoothingOutcome& o = p.smoothing;
  char buffer[300];
  std::snprintf(buffer, sizeof buffer,
                ", null-space smoothing: %d of %d steps accepted, S %.4g -> %.4g",
                o.accepted, static_cast<int>(o.steps.size()), o.initial, o.final);
  std::string text = buffer;
  for (size_t k = 0; k < o.variation_before.size() && k < o.variation_after.size(); ++k) {
    const std::string& name = o.variation_before[k].name;
    if (name != "wx" && name != "wy" && name != "wz") continue;
    std::snprintf(buffer, sizeof buffer, ", TV(%s) %.3g -> %.3g", name.c_str(),
                  o.variation_before[k].total, o.variation_after[k].total);
    text += buffer;
  }
  if (!o.stopped_by.empty()) text += " (stopped at " + o.stopped_by + ")";
  return text;
}

// What an interrupted solve left in the layout, for the solution file's message.
std::string InterruptedMessage(int signal, const HomotopyResult& result) {
  const HomotopyStep& last = result.steps.back();
  const bool first_stage = last.stage == "feasibility" || last.stage == "seeded";
  std::string saved = last.stage == "ipopt" ? "saved IPOPT's last iterate"
                      : first_stage         ? "saved the feasibility stage's best iterate"
                                    : "saved the last feasible point of the homotopy";
  return "interrupted by " + SignalName(signal) + " in step " +
         std::to_string(last.step) + " (" + last.stage + "); " + saved;
}

int Run(const SolveOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  // From here on SIGINT and SIGTERM are polled by the solver instead of ending the
  // process, so that the point reached is saved (complete files only) before exiting.
  const ScopedInterruptHandler interrupt_handler;
  hl20::Hl20Setup setup = hl20::ReadHl20ProblemFile(o.problem_file);
  SolutionData warm_start;
  hl20::Hl20Start from;
  if (!o.warm_start.empty()) {
    try {
      warm_start = ReadSolutionFile(o.warm_start);
    } catch (const SolutionFileError& e) {
      throw std::invalid_argument("--warm-start " + o.warm_start + ": " + e.what());
    }
    from.warm_start = &warm_start;
    from.warm_start_name = o.warm_start;
    setup.scheme = warm_start.scheme();  // unless the command line says otherwise
  }
  setup.scheme = ChooseScheme(o, setup.scheme);
  if (o.fixed_mesh && o.mesh_tolerance > 0)
    throw std::invalid_argument(
        "--fixed-mesh and --mesh-tolerance contradict each other");
  if (o.fixed_mesh) setup.refine_mesh = false;
  if (o.mesh_tolerance > 0) {
    setup.refine_mesh = true;
    setup.mesh.tolerance = o.mesh_tolerance;
  }
  // A refinement option on a fixed mesh is a usage error that names it.
  auto needs_refinement = [&setup](const std::string& option) {
    if (!setup.refine_mesh)
      throw std::invalid_argument(option + " needs mesh refinement");
  };
  if (!o.mesh_smoothing.empty()) {
    needs_refinement("--mesh-smoothing");
    setup.mesh.smoothing = o.mesh_smoothing == "last"    ? MeshSmoothing::kLastMesh
                           : o.mesh_smoothing == "every" ? MeshSmoothing::kEveryPass
                                                         : MeshSmoothing::kFirstMesh;
  }
  if (o.mesh_carried_bracket >= 0) {
    needs_refinement("--mesh-carried-bracket");
    setup.mesh.carried_bracket_within = o.mesh_carried_bracket;
  }
  if (o.mesh_bisect_within >= 0) {
    needs_refinement("--mesh-bisect-within");
    setup.mesh.bisect_within = o.mesh_bisect_within;
  }
  if (!o.abs_continuation.empty()) {
    setup.abs_continuation_deg.clear();
    if (o.abs_continuation != "none") {
      std::stringstream list(o.abs_continuation);
      std::string item;
      while (std::getline(list, item, ',')) {
        char* end = nullptr;
        const double e = std::strtod(item.c_str(), &end);
        const std::string error =
            item.empty() || *end != '\0'
                ? std::string("must be a number (deg)")
                : hl20::AbsContinuationStepError(setup.abs_continuation_deg, e);
        if (!error.empty())
          throw std::invalid_argument(
              "--abs-continuation: '" + item + "' " + error + " (a decreasing list in " +
              hl20::AbsSmoothingRange(false) + ", e.g. 8,4,2,1,0.5,0.25, or none)");
        setup.abs_continuation_deg.push_back(e);
      }
    }
  }
  if (o.first_mesh_on_easier_model) {
    needs_refinement("--first-mesh-on-easier-model");
    if (setup.abs_continuation_deg.empty())
      throw std::invalid_argument(
          "--first-mesh-on-easier-model needs model continuation (--abs-continuation "
          "or homotopy.abs_smoothing_continuation_deg)");
    setup.mesh.first_mesh_on_easier_model = true;
  }
  if (o.mesh_max_lambda_h > 0) {
    needs_refinement("--mesh-max-lambda-h");
    setup.mesh.max_lambda_h = o.mesh_max_lambda_h;
  }
  const int smooth_steps = o.smooth_steps >= 0
                               ? o.smooth_steps
                               : (setup.refine_mesh ? setup.mesh_smooth_steps : 0);
  if (o.smooth_steps > 0 && o.solver == "ipopt")
    throw std::invalid_argument(
        "--smooth-steps is a stage of the ceres homotopy, not of ipopt");
  if (!o.smooth_only.empty() && smooth_steps == 0)
    throw std::invalid_argument("--smooth-only needs --smooth-steps");
  for (const std::string& name : o.smooth_only) {
    bool known = false;
    for (const StateGroupDecl& g : setup.problem.spec().groups)
      for (const NamedQuantity& q : g.states) known = known || q.name == name;
    for (const NamedQuantity& q : setup.problem.spec().controls)
      known = known || q.name == name;
    if (!known)
      throw std::invalid_argument("--smooth-only: no state or control named " + name);
  }
  if (o.smooth > 0 && o.solver == "ipopt")
    throw std::invalid_argument(
        "--smooth is a stage of the ceres homotopy, not of ipopt");
  if (o.ipopt_primal_only && (o.solver != "ipopt" || o.warm_start.empty()))
    throw std::invalid_argument(
        "--ipopt-primal-only needs --solver ipopt and --warm-start");
  if (o.ipopt_warm_mu > 0 && (o.solver != "ipopt" || o.warm_start.empty()))
    throw std::invalid_argument("--ipopt-warm-mu needs --solver ipopt and --warm-start");
  if (setup.refine_mesh && o.solver == "ipopt")
    throw std::invalid_argument("--solver ipopt solves one mesh: add --fixed-mesh");
  if (!setup.abs_continuation_deg.empty() && o.solver == "ipopt")
    throw std::invalid_argument(
        "model continuation (--abs-continuation, "
        "homotopy.abs_smoothing_continuation_deg) "
        "is a stage of the ceres homotopy, not of ipopt: add --abs-continuation none");
  if (from.warm_start != nullptr) {
    try {
      hl20::MakeStartLayout(setup, from);  // fails here, before --out is created
    } catch (const SolutionFileError& e) {
      throw std::invalid_argument("--warm-start " + o.warm_start + ": " + e.what());
    }
  }
  const ProblemSpec& spec = setup.problem.spec();
  if (mkdir(o.out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    throw std::runtime_error("cannot create " + o.out_dir);
  }

  HomotopySettings settings;
  settings.ceres_reports = o.ceres_reports;
  settings.evaluation_threads = o.threads;
  if (o.max_steps > 0) settings.max_steps = o.max_steps;
  if (o.objective_step == "al")
    settings.objective_step = ObjectiveStepKind::kAugmentedLagrangian;
  if (o.objective_step == "tangent")
    settings.objective_step = ObjectiveStepKind::kTangentPredictor;
  if (o.objective_step == "sqp") settings.objective_step = ObjectiveStepKind::kSqp;
  const std::pair<const char*, int> tangent_only[] = {
      {"--quasi-newton", o.quasi_newton_memory},
      {"--newton-cg", o.newton_cg},
      {"--corrector-iterations", o.corrector_iterations}};
  for (const auto& [option, value] : tangent_only)
    if (value > 0 && o.objective_step != "tangent")
      throw std::invalid_argument(std::string(option) +
                                  " needs --objective-step tangent");
  if (o.finish_steps > 0 && o.objective_step != "tangent" && o.objective_step != "sqp")
    throw std::invalid_argument("--finish-steps needs --objective-step tangent or sqp");
  settings.tangent.quasi_newton_memory = o.quasi_newton_memory;
  settings.tangent.newton_cg_iterations = o.newton_cg;
  settings.tangent.corrector_iterations = o.corrector_iterations;
  settings.tangent.finish_steps = o.finish_steps;
  if (o.objective_step == "sqp" && o.finish_steps == 0)
    settings.tangent.finish_steps = kDefaultSqpSteps;
  const double smoothing_weight =
      o.solver == "ipopt" ? 0 : (o.smooth >= 0 ? o.smooth : kDefaultSmoothingWeight);
  settings.smoothing_weight = smoothing_weight;
  settings.null_space_smoothing.max_steps = o.solver == "ipopt" ? 0 : smooth_steps;
  settings.null_space_smoothing.quantities = o.smooth_only;
  if (o.smooth_damping > 0)
    settings.null_space_smoothing.initial_damping = o.smooth_damping;
  if (o.smooth_polish_iterations > 0)
    settings.null_space_smoothing.polish_iterations = o.smooth_polish_iterations;
  // A time limit ends the solve like a signal does, the point reached saved, but exits 3.
  bool timed_out = false;
  settings.stop_requested = [&timed_out, &o, start] {
    if (InterruptRequested()) return true;
    if (o.time_limit > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
            o.time_limit) {
      timed_out = true;
    }
    return timed_out;
  };
  if (!o.quiet) {
    std::fprintf(
        stderr, "ttc solve %s, scheme %s, solver %s, start %s, evaluation threads %d\n",
        o.problem_file.c_str(), setup.scheme.Describe().c_str(), o.solver.c_str(),
        o.warm_start.empty() ? "the guess" : o.warm_start.c_str(), o.threads);
    std::fprintf(stderr, "%4s %-11s %10s %10s %11s %11s %6s %8s %s\n", "step", "stage",
                 "target", "cost", "max_defect", "max_path", "iters", "seconds", "V(tf)");
  }
  auto progress = [&](const HomotopyStep& s) {
    if (o.quiet) return;
    std::fprintf(stderr, "%4d %-11s %10.4f %10.3e %11.3e %11.3e %6d %8.2f %.4f %s",
                 s.step, s.stage.c_str(), s.target, s.cost, s.max_scaled_defect,
                 s.max_path_violation, s.iterations, s.seconds, s.objective,
                 s.feasible ? "feasible" : "not feasible");
    if (s.smoothing_cost > 0)
      std::fprintf(stderr, " (smoothing cost %.3e)", s.smoothing_cost);
    if (s.corrections > 0)
      std::fprintf(stderr, " (after %d Gauss-Newton corrections)", s.corrections);
    if (!s.worst.empty()) std::fprintf(stderr, "; worst: %s", s.worst.c_str());
    std::fprintf(stderr, "\n");
  };
  hl20::Hl20Solution solved;
  MeshOutcome mesh;
  if (o.solver == "ipopt") {
    IpoptSettings ipopt;
    ipopt.warm = from.warm_start != nullptr;
    ipopt.start_duals_from_estimate = ipopt.warm && !o.ipopt_primal_only;
    ipopt.print_level = o.ipopt_print_level;
    ipopt.stop_requested = settings.stop_requested;
    ipopt.max_iterations = o.ipopt_max_iterations;
    ipopt.warm_mu_fixed = o.ipopt_warm_mu;
    ipopt.hessian =
        o.ipopt_hessian == "exact" ? IpoptHessian::kExact : IpoptHessian::kLimitedMemory;
    solved = hl20::SolveHl20WithIpopt(setup, ipopt, from);
    progress(solved.result.steps.back());
  } else {
    auto pass_done = [&o](const MeshPass& p) {
      if (o.quiet) return;
      std::string groups;
      for (double e : p.group_max_error) {
        char b[32];
        std::snprintf(b, sizeof b, "%s%.3g", groups.empty() ? "" : "/", e);
        groups += b;
      }
      std::fprintf(
          stderr,
          "mesh pass: segments %s, largest local error %.3g (per group %s), "
          "V(tf) %.4f%s, %s, %d iterations, %.1f s%s%s\n",
          internal::SegmentsText(p.scheme).c_str(), p.max_error, groups.c_str(),
          p.objective,
          p.easier_model.empty() ? ""
                                 : (" on the easier model " + p.easier_model).c_str(),
          p.feasible ? "feasible" : ("NOT feasible (" + p.worst_violation + ")").c_str(),
          p.iterations, p.seconds, SmoothingText(p).c_str(),
          p.split_fraction < 1
              ? (", made by bisecting " + FractionText(p.split_fraction) +
                 " of the previous feasible mesh's flagged segments")
                    .c_str()
              : "");
    };
    solved = hl20::SolveHl20(setup, settings, progress, from, &mesh, pass_done);
  }
  const HomotopyResult& result = solved.result;
  VariableLayout* layout = solved.layout.get();
  const CrossGridMap* map = solved.map.get();
  const Scheme solved_scheme = SchemeOfLayout(setup.scheme.name, *layout);
  const bool mesh_ok = !setup.refine_mesh || mesh.mesh_converged;

  // Size of what was solved, for the file.
  SolutionSize size;
  size.paper = CountPaperSize(spec, solved_scheme);
  {
    TranscriptionOptions probe_options;
    probe_options.constraint_functions = true;
    Transcription probe = BuildTranscription(setup.problem, *map, layout, probe_options);
    const JacobianStructure s =
        ProbeJacobianStructure(&probe, layout, ParameterScales(spec, *layout), 3, 1);
    size.structural_nonzeros = s.nonzeros();
    size.solver_parameters = probe.problem->NumParameters();
    size.solver_residuals = probe.problem->NumResiduals();
  }
  SolutionStatus status;
  status.converged = result.converged;
  status.feasible = result.feasible;
  status.max_scaled_defect = result.report.defect.value;
  status.max_path_violation =
      std::max(result.report.path.value, result.report.terminal.value);
  status.max_bound_violation = result.report.bound.value;
  status.homotopy_steps = static_cast<int>(result.steps.size());
  status.solver_iterations = result.solver_iterations;
  status.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  status.message = result.message;
  if (result.interrupted && !timed_out) {
    status.message = InterruptedMessage(InterruptSignal(), result);
  } else if (timed_out) {
    char buffer[120];
    std::snprintf(buffer, sizeof buffer,
                  "stopped at the time limit (%g s) in step %d (%s); ", o.time_limit,
                  result.steps.back().step, result.steps.back().stage.c_str());
    status.message = buffer + result.message;
  }
  nlohmann::json solution =
      SolutionJson(spec, solved_scheme, *layout, setup.problem.vehicle().rate_damping,
                   "touchdown_velocity", status, size);
  solution["model"]["aero"] = setup.problem.vehicle().AeroModelName();
  if (smoothing_weight > 0) {
    solution["smoothing"] = {
        {"what",
         "after the bracket, with the objective bound held: constraint residuals + "
         "weight^2 x squared scaled second differences of every state over its nodes "
         "and every control over its control points, then polished to feasibility "
         "(docs/smoothing.md)"},
        {"weight", smoothing_weight},
        {"applied", result.smoothed}};
  }
  if (!result.null_space_smoothing.steps.empty()) {
    const NullSpaceSmoothingOutcome& ns = result.null_space_smoothing;
    nlohmann::json steps = nlohmann::json::array();
    for (const SmoothingStepRecord& r : ns.steps) {
      steps.push_back({{"damping", r.damping},
                       {"S_before", r.before},
                       {"S_predicted", r.predicted},
                       {"S_corrected", r.corrected},
                       {"S_after", r.after},
                       {"violation_after_step", r.max_defect},
                       {"violation_after_step_at", r.violation_where},
                       {"violation_after_corrections", r.corrected_defect},
                       {"corrections", r.corrections},
                       {"linear_residual", r.linear_residual},
                       {"step_norm", r.step_norm},
                       {"active_rows", r.active_rows},
                       {"initially_active_inequalities", r.initially_active_inequalities},
                       {"active_inequalities", r.active_inequalities},
                       {"added", r.added},
                       {"passes", r.passes},
                       {"clipped", r.clipped},
                       {"feasible", r.feasible},
                       {"accepted", r.accepted},
                       {"step_seconds", r.seconds}});
    }
    solution["null_space_smoothing"] = {
        {"what",
         "after the bracket, with the objective bound held: steps minimizing S, the "
         "squared scaled second differences, subject to the linearized active "
         "constraints, each polished to feasibility (src/solve/smoothing_step.h, "
         "docs/smoothing.md)"},
        {"quantities", o.smooth_only},
        {"S_initial", ns.initial},
        {"S_final", ns.final},
        {"accepted", ns.accepted},
        {"steps", steps}};
  }
  if (result.diagnosis.ran) solution["diagnosis"] = ToJson(result.diagnosis);
  if (setup.refine_mesh && !mesh.history.empty()) {
    solution["mesh"] = MeshSectionJson(mesh);
    solution["accuracy"] = AccuracySectionJson(mesh.local_error, mesh.tolerance);
  }
  // First-order measures at the returned point (src/check/multipliers.h): reported,
  // whatever the status; nothing here claims optimality.
  std::string optimality_line;
  try {
    const MultiplierOptions multiplier_options = CertificateMultiplierOptions();
    const MultiplierEstimate m =
        EstimateMultipliersAt(setup.problem, *map, layout, multiplier_options);
    solution["multipliers"] =
        MultipliersSectionJson(m, CostatesFromMultipliers(m, spec, *layout));
    solution["optimality"] = OptimalitySectionJson(m, multiplier_options);
    optimality_line = DescribeOptimality(m);
  } catch (const std::exception& e) {
    optimality_line = std::string("no multiplier estimates: ") + e.what();
  }
  WriteSolution(solution, spec, *layout, o.out_dir, "solution");
  if (!o.quiet) {
    std::fprintf(stderr,
                 "%s\nworst: defect %.3e at %s; path %.3e at %s; terminal %.3e at %s; "
                 "bound %.3e at %s\n",
                 status.message.c_str(), result.report.defect.value,
                 result.report.defect.where.c_str(), result.report.path.value,
                 result.report.path.where.c_str(), result.report.terminal.value,
                 result.report.terminal.where.c_str(), result.report.bound.value,
                 result.report.bound.where.c_str());
    std::fprintf(stderr, "%s\n", optimality_line.c_str());
  }
  std::printf(
      "%s: touchdown velocity %.4f m/s, final time %.3f s, %s, %s%s; wrote "
      "%s/solution.json\n",
      solved_scheme.Describe().c_str(), result.objective, *layout->final_time(),
      result.converged ? "converged" : "NOT converged",
      result.feasible ? "feasible" : "NOT feasible",
      !setup.refine_mesh ? ""
      : mesh_ok          ? ", local error within the mesh tolerance"
                         : ", local error NOT within the mesh tolerance",
      o.out_dir.c_str());
  if (result.interrupted && !timed_out) return ExitCodeForSignal(InterruptSignal());
  return result.converged && result.feasible && mesh_ok ? kExitOk : kExitNotConverged;
}

}  // namespace

void RegisterSolveCommand(CLI::App& app) {
  auto options = std::make_shared<SolveOptions>();
  CLI::App* cmd = app.add_subcommand(
      "solve",
      "Solve the HL-20 problem: feasibility, then the homotopy to the minimum V(tf)");
  cmd->add_option("problem", options->problem_file,
                  "problem file (problems/hl20/hl20.json)")
      ->required();
  cmd->add_option("--scheme", options->scheme, "override: standard or two-timescale")
      ->check(CLI::IsMember({"standard", "two-timescale"}));
  cmd->add_option("--segments", options->segments, "override: coarse segments")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--ratio", options->ratio, "override: fine per coarse segment")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--out", options->out_dir, "output folder (default: out)");
  cmd->add_flag("--quiet", options->quiet, "no progress lines on stderr");
  cmd->add_flag("--ceres-reports", options->ceres_reports,
                "print Ceres' full report of every homotopy step on stderr");
  cmd->add_option("--threads", options->threads,
                  "threads that evaluate the residual blocks ahead of the solver's own "
                  "loop (default 2); the output is the same byte for byte at any count")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--max-steps", options->max_steps,
                  "stop the homotopy after this many solver stages, feasibility "
                  "included (default 40); not converged unless the optimum was "
                  "bracketed by then")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--solver", options->solver,
                  "ceres: the feasibility homotopy (default); ipopt: IPOPT on the same "
                  "NLP (see --ipopt-hessian; MUMPS)")
      ->check(CLI::IsMember({"ceres", "ipopt"}));
  cmd->add_option("--warm-start", options->warm_start,
                  "start from this solution file instead of the guess; its scheme is "
                  "solved unless --scheme/--segments/--ratio say otherwise, and then "
                  "its point is carried onto that mesh by its own interpolants (mesh "
                  "continuation); carried so with --fixed-mesh and --objective-step "
                  "sqp or tangent, the first stage is held under the file's V(tf) + 2 "
                  "m/s (unbounded only if that fails; docs/objective-step.md)");
  cmd->add_option("--ipopt-print-level", options->ipopt_print_level,
                  "IPOPT's own log on stdout (0-12, 5 = a line per iteration)")
      ->check(CLI::Range(0, 12));
  cmd->add_option("--ipopt-max-iterations", options->ipopt_max_iterations,
                  "IPOPT's max_iter (default 3000)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--ipopt-hessian", options->ipopt_hessian,
                  "limited-memory: IPOPT's L-BFGS (default); exact: the Lagrangian's "
                  "Hessian, block by block, by central differences of the autodiff "
                  "Jacobian")
      ->check(CLI::IsMember({"limited-memory", "exact"}));
  cmd->add_flag("--ipopt-primal-only", options->ipopt_primal_only,
                "with --warm-start: start IPOPT from the file's point only; by default "
                "its multipliers start from the least-squares estimate at that point "
                "(docs/optimality.md)");
  cmd->add_option("--ipopt-warm-mu", options->ipopt_warm_mu,
                  "with --warm-start: IPOPT's mu_init (default: 1e-9 from a certified "
                  "start, 1e-6 otherwise)")
      ->check(CLI::Range(1e-14, 1.0));
  cmd->add_option("--time-limit", options->time_limit,
                  "stop either solver after this many seconds of wall time, saving the "
                  "point reached (exit 3, not converged)")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--mesh-tolerance", options->mesh_tolerance,
                  "refine the mesh, each group on its own, until every segment's local "
                  "error is at most this fraction of each state's scale (overrides the "
                  "problem file's mesh.tolerance)")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
         "--mesh-smoothing", options->mesh_smoothing,
         "with refinement and smoothing steps: the passes that smooth: first (the "
         "start mesh), last (the mesh that meets the tolerance, solved once more) "
         "or every (overrides the problem file's mesh.smoothing, default first)")
      ->check(CLI::IsMember({"first", "last", "every"}));
  cmd->add_option("--mesh-bisect-within", options->mesh_bisect_within,
                  "with refinement: solve the passes to their first feasible point only "
                  "until a pass's largest local error is at most this many times the "
                  "tolerance, then bisect on every pass (0: every pass bisects; "
                  "overrides the problem file's mesh.bisect_within, default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--mesh-carried-bracket", options->mesh_carried_bracket,
                  "with refinement: a pass whose largest local error was at most this "
                  "many times the tolerance gives the next pass the bound it did not "
                  "reach as its bisection's lower end (0: every pass brackets on its "
                  "own)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--mesh-max-lambda-h", options->mesh_max_lambda_h,
                  "with refinement: also split every segment until its group's largest "
                  "Jacobian eigenvalue modulus times its length is at most this "
                  "(docs/stiffness.md; default 0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--smooth", options->smooth,
                  "weight of the smoothing stage after the homotopy (docs/smoothing.md): "
                  "selects a smooth point among the feasible ones with V(tf) held; 0 "
                  "turns it off")
      ->check(CLI::Range(0.0, 1e3));
  cmd->add_option("--smooth-steps", options->smooth_steps,
                  "steps of the null-space smoothing stage after the homotopy "
                  "(docs/smoothing.md): each minimizes the second differences subject "
                  "to the linearized active constraints with V(tf) held, then polishes "
                  "to feasibility; kept only if feasible and smoother. With mesh "
                  "refinement it runs on the passes --mesh-smoothing names. 0: off; "
                  "default: the problem file's mesh.smooth_steps when refining, else off")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--smooth-only", options->smooth_only,
                  "with --smooth-steps: the states and controls whose second differences "
                  "are smoothed (default: all)")
      ->delimiter(',');
  cmd->add_option(
         "--smooth-damping", options->smooth_damping,
         "with --smooth-steps: the first step's damping mu (a trust region in "
         "the scaled variables; x10 on a rejected step, x0.3 on an accepted one)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--smooth-polish-iterations", options->smooth_polish_iterations,
                  "with --smooth-steps: each polish's iteration limit")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--objective-step", options->objective_step,
                  "how the homotopy lowers V(tf) from the first feasible point: "
                  "bisection (of an upper bound, the default), tangent (the same "
                  "bound steps, each from the last feasible point moved along the "
                  "projected objective gradient; stops on the first-order certificate) "
                  "al (augmented Lagrangian with V(tf) as the objective, then a "
                  "polish under the bound reached) or sqp (from the first feasible "
                  "point, the SQP steps of --finish-steps alone, default " +
                      std::to_string(kDefaultSqpSteps) +
                      "; stops on the first-order certificate); "
                      "docs/objective-step.md")
      ->check(CLI::IsMember({"bisection", "tangent", "al", "sqp"}));
  cmd->add_option("--quasi-newton", options->quasi_newton_memory,
                  "with --objective-step tangent: steps of a limited-memory BFGS model "
                  "of the reduced Hessian with this many pairs, each aiming at the "
                  "V(tf) the model predicts (0: the projected gradient alone)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--newton-cg", options->newton_cg,
                  "with --objective-step tangent: truncated Newton steps on the tangent "
                  "space (projected conjugate gradients in a trust region, the "
                  "Lagrangian's Hessian by differences) with at most this many Hessian "
                  "products each, each aiming at the V(tf) the model predicts (0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--finish-steps", options->finish_steps,
                  "with --objective-step tangent: after the predictor stops "
                  "uncertified (with sqp: from the first feasible point), up to this "
                  "many SQP steps (an active-set QP of the "
                  "Lagrangian's Hessian and the linearized rows, then Gauss-Newton "
                  "corrections; no Levenberg-Marquardt corrector), each kept when "
                  "feasible and lower; stops certified when the first-order error is "
                  "at most 1e-6 (0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--corrector-iterations", options->corrector_iterations,
                  "with --objective-step tangent: the Levenberg-Marquardt corrector's "
                  "iteration limit after each prediction (0: the step limit, 400)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--abs-continuation", options->abs_continuation,
                  "model continuation: solve with TM-4302's |x| smoothed to each e "
                  "(deg, comma-separated, decreasing, e.g. 8,4,2,1,0.5,0.25), each from "
                  "the last's point, then the exact model from there (docs/kinks.md); "
                  "none: off (overrides the problem file's "
                  "homotopy.abs_smoothing_continuation_deg)");
  cmd->add_flag(
      "--first-mesh-on-easier-model", options->first_mesh_on_easier_model,
      "with refinement and --abs-continuation: solve and smooth the first mesh on "
      "the last smoothed model only; the later passes solve the exact model "
      "(docs/kinks.md)");
  cmd->add_flag("--fixed-mesh", options->fixed_mesh,
                "solve exactly the mesh given (the scheme's, or the warm start's), "
                "without refinement");
  cmd->final_callback([options]() {
    int code;
    try {
      code = Run(*options);
    } catch (const hl20::ProblemFileError& e) {
      std::cerr << "ttc solve: " << options->problem_file << ": " << e.what() << "\n";
      code = kExitBadInput;
    } catch (const std::invalid_argument& e) {
      std::cerr << "ttc solve: " << e.what() << "\n";
      code = kExitBadInput;
    } catch (const std::runtime_error& e) {
      std::cerr << "ttc solve: " << e.what() << "\n";
      code = kExitBadInput;
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
