// `ttc size`: problem size of a scheme in the paper's counting and in this program's
// own Ceres problem, with its true structural sparsity; optional Matrix Market export.
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/check/jacobian_structure.h"
#include "src/cli/commands.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace ttc::cli {
namespace {

struct SizeOptions {
  std::string scheme = "two-timescale";
  int segments = 12;
  int ratio = 4;
  bool json = false;
  std::string mtx_path;
};

int Run(const SizeOptions& o) {
  const hl20::Hl20Problem problem;
  const ProblemSpec& spec = problem.spec();
  const Scheme scheme = o.scheme == "standard"
                            ? StandardScheme(2, o.segments)
                            : TwoTimescaleScheme(2, o.segments, o.ratio);
  const PaperSize paper = CountPaperSize(spec, scheme);

  std::unique_ptr<VariableLayout> layout = MakeLayout(spec, scheme);
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  hl20::FillGuess(hl20::Hl20Guess{}, layout.get());
  ApplyBoundaryConditions(spec, layout.get());
  Transcription solver_problem = BuildTranscription(problem, *map, layout.get(), {});
  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  Transcription probe = BuildTranscription(problem, *map, layout.get(), probe_options);
  const JacobianStructure structure =
      ProbeJacobianStructure(&probe, layout.get(), ParameterScales(spec, *layout), 3, 1);
  const SparsitySummary s = Summarize(solver_problem, structure);

  if (!o.mtx_path.empty()) {
    WriteMatrixMarket(
        structure,
        {"ttc Jacobian of " + spec.name + ", scheme " + scheme.Describe(),
         "rows: residuals (defects, path and terminal constraint functions, "
         "bounds), scaled as in the solver; columns: free parameters",
         "pattern: union of nonzeros at the initial guess and 3 random "
         "perturbations; values: at the initial guess",
         "labels: " + o.mtx_path + ".labels.csv"},
        o.mtx_path, o.mtx_path + ".labels.csv");
  }

  if (o.json) {
    nlohmann::json j = {
        {"problem", spec.name},
        {"scheme", {{"name", scheme.name}, {"segments", scheme.segments}}},
        {"paper",
         {{"nlp_parameters", paper.nlp_parameters},
          {"nlp_constraints", paper.nlp_constraints},
          {"jacobian_dense_elements", paper.jacobian_dense_elements}}},
        {"ceres",
         {{"parameter_blocks", s.parameter_blocks},
          {"parameters", s.parameters},
          {"free_parameters", s.free_parameters},
          {"residual_blocks", s.residual_blocks},
          {"residuals", s.residuals},
          {"jacobian_structural_nonzeros", s.structural_nonzeros},
          {"density", s.density},
          {"row_nonzeros",
           {{"min", s.row_nonzeros_min},
            {"median", s.row_nonzeros_median},
            {"max", s.row_nonzeros_max}}}}}};
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  auto grouped = [](int64_t v) {
    std::string digits = std::to_string(v), out;
    for (size_t i = 0; i < digits.size(); ++i) {
      if (i && (digits.size() - i) % 3 == 0) out += ',';
      out += digits[i];
    }
    return out;
  };
  std::cout << spec.name << ", scheme " << scheme.Describe() << "\n"
            << "paper's counting (Table 1):\n"
            << "  NLP parameters                 " << grouped(paper.nlp_parameters)
            << "\n"
            << "  constraints                    " << grouped(paper.nlp_constraints)
            << "\n"
            << "  elements in Jacobian (dense)   "
            << grouped(paper.jacobian_dense_elements) << "\n"
            << "this program's Ceres problem:\n"
            << "  parameter blocks               " << s.parameter_blocks << "\n"
            << "  parameters                     " << s.parameters << " ("
            << s.free_parameters << " free; boundary conditions are constant)\n"
            << "  residual blocks                " << s.residual_blocks << "\n"
            << "  residuals                      " << s.residuals << "\n"
            << "  Jacobian structural nonzeros   " << grouped(s.structural_nonzeros)
            << "\n"
            << "  density                        " << std::setprecision(4) << s.density
            << "\n"
            << "  nonzeros per row min/median/max " << s.row_nonzeros_min << " / "
            << s.row_nonzeros_median << " / " << s.row_nonzeros_max << "\n";
  if (!o.mtx_path.empty()) {
    std::cout << "wrote " << o.mtx_path << " and " << o.mtx_path << ".labels.csv\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterSizeCommand(CLI::App& app) {
  auto options = std::make_shared<SizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "size", "Problem size of a scheme: the paper's counting and the Ceres problem's");
  cmd->add_option("--scheme", options->scheme, "standard or two-timescale")
      ->check(CLI::IsMember({"standard", "two-timescale"}));
  cmd->add_option("--segments", options->segments,
                  "segments of the coarse (translational) grid")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--ratio", options->ratio,
                  "fine segments per coarse segment (two-timescale only)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", options->json, "print JSON");
  cmd->add_option("--mtx", options->mtx_path,
                  "write the Jacobian at the initial guess as Matrix Market to this path "
                  "(labels beside it, PATH.labels.csv)");
  cmd->final_callback([options]() {
    int code;
    try {
      code = Run(*options);
    } catch (const std::invalid_argument& e) {
      std::cerr << "ttc size: " << e.what() << "\n";
      code = kExitBadInput;
    } catch (const std::runtime_error& e) {
      std::cerr << "ttc size: " << e.what() << "\n";
      code = 1;
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
