// `ttc trim`: maximum-lift pitch trim at one angle of attack and the touchdown floor.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "problems/hl20/trim.h"
#include "src/cli/commands.h"

namespace ttc::cli {
namespace {

constexpr const char* kSurfaceNames[aero::kNumSurfaces] = {
    "d_bful", "d_bfur", "d_bfll", "d_bflr", "d_wfl", "d_wfr", "d_r"};

struct TrimOptions {
  double alpha_deg = 15.0;
  bool json = false;
};

int Run(const TrimOptions& o) {
  const TrimResult t = MaximumLiftPitchTrim(o.alpha_deg);
  if (o.json) {
    nlohmann::json deflections;
    for (int i = 0; i < aero::kNumSurfaces; ++i) {
      deflections[kSurfaceNames[i]] = t.deflections_deg[i];
    }
    nlohmann::json j = {{"alpha_deg", t.alpha_deg},
                        {"feasible", t.feasible},
                        {"deflections_deg", deflections},
                        {"CL", t.cl},
                        {"CD", t.cd},
                        {"Cm", t.coefficients.cm},
                        {"touchdown_floor_mps", t.touchdown_floor_mps}};
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
  } else if (t.feasible) {
    std::cout << std::setprecision(8) << "alpha " << t.alpha_deg
              << " deg, beta 0, no rates\n"
              << "maximum-lift pitch trim within the paper's control bounds:\n";
    for (int i = 0; i < aero::kNumSurfaces; ++i) {
      std::cout << "  " << std::left << std::setw(7) << kSurfaceNames[i] << std::right
                << std::setw(12) << t.deflections_deg[i] << " deg\n";
    }
    std::cout << "CL " << t.cl << "\nCD " << t.cd << "\nCm " << t.coefficients.cm
              << "\ntouchdown-velocity floor sqrt(2 m g0 / (rho0 S CL)) = "
              << t.touchdown_floor_mps << " m/s\n";
  } else {
    std::cerr << "no setting within the control bounds trims Cm to zero at alpha "
              << o.alpha_deg << " deg\n";
  }
  return t.feasible ? kExitOk : kExitNotConverged;
}

}  // namespace

void RegisterTrimCommand(CLI::App& app) {
  auto options = std::make_shared<TrimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "trim", "Maximum-lift pitch trim at an angle of attack, and the touchdown floor");
  cmd->add_option("--alpha", options->alpha_deg, "angle of attack, deg")
      ->required()
      ->check(CLI::Range(-10.0, 30.0));
  cmd->add_flag("--json", options->json, "print JSON");
  cmd->final_callback([options]() {
    if (!std::isfinite(options->alpha_deg)) {
      throw CLI::ValidationError("--alpha", "must be a finite number");
    }
    const int code = Run(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
