// `ttc aero`: the six TM-4302 body-axis coefficients at one point.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "aero/tm4302.h"
#include "problems/hl20/vehicle.h"
#include "src/cli/commands.h"

namespace ttc::cli {
namespace {

struct AeroOptions {
  double alpha_deg = 0, beta_deg = 0;
  std::array<double, aero::kNumSurfaces> deflections_deg{};
  bool rate_damping = false;
  double p = 0, q = 0, r = 0, airspeed = 100;  // rad/s, m/s
  bool json = false;
};

constexpr const char* kSurfaceOptionNames[aero::kNumSurfaces] = {
    "--d_bful", "--d_bfur", "--d_bfll", "--d_bflr", "--d_wfl", "--d_wfr", "--d_r"};
constexpr const char* kSurfaceHelp[aero::kNumSurfaces] = {
    "upper left body flap, deg (trailing edge down +)",
    "upper right body flap, deg (trailing edge down +)",
    "lower left body flap, deg (trailing edge down +)",
    "lower right body flap, deg (trailing edge down +)",
    "left wing flap (elevon), deg (trailing edge down +)",
    "right wing flap (elevon), deg (trailing edge down +)",
    "rudder, deg (trailing edge left +)"};

int Run(const AeroOptions& o) {
  const hl20::Vehicle vehicle;
  aero::BodyRates<double> rates{
      o.p, o.q, o.r, o.airspeed, vehicle.reference_span, vehicle.reference_chord};
  const aero::AeroCoefficients<double> c = aero::BodyCoefficients(
      o.alpha_deg, o.beta_deg, o.deflections_deg, o.rate_damping ? &rates : nullptr);
  if (o.json) {
    nlohmann::json j = {{"alpha_deg", o.alpha_deg},
                        {"beta_deg", o.beta_deg},
                        {"rate_damping", o.rate_damping},
                        {"CX", c.cx},
                        {"CY", c.cy},
                        {"CZ", c.cz},
                        {"Cl", c.cl},
                        {"Cm", c.cm},
                        {"Cn", c.cn}};
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
  } else {
    std::cout << std::setprecision(10);
    std::cout << "CX " << c.cx << "\nCY " << c.cy << "\nCZ " << c.cz << "\nCl " << c.cl
              << "\nCm " << c.cm << "\nCn " << c.cn << "\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterAeroCommand(CLI::App& app) {
  auto options = std::make_shared<AeroOptions>();
  CLI::App* cmd = app.add_subcommand(
      "aero", "Print the TM-4302 body-axis coefficients CX CY CZ Cl Cm Cn at one point");
  cmd->add_option("--alpha", options->alpha_deg, "angle of attack, deg")->required();
  cmd->add_option("--beta", options->beta_deg, "sideslip, deg")->required();
  for (int i = 0; i < aero::kNumSurfaces; ++i) {
    cmd->add_option(kSurfaceOptionNames[i], options->deflections_deg[i], kSurfaceHelp[i]);
  }
  cmd->add_flag("--rate-damping", options->rate_damping,
                "add the Table A11 dynamic derivatives (off by default)");
  cmd->add_option("--p", options->p, "roll rate, rad/s (with --rate-damping)");
  cmd->add_option("--q", options->q, "pitch rate, rad/s (with --rate-damping)");
  cmd->add_option("--r", options->r, "yaw rate, rad/s (with --rate-damping)");
  cmd->add_option("--V", options->airspeed, "airspeed, m/s (with --rate-damping)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", options->json, "print JSON");
  cmd->final_callback([options]() {
    for (double v : {options->alpha_deg, options->beta_deg, options->p, options->q,
                     options->r, options->airspeed}) {
      if (!std::isfinite(v))
        throw CLI::ValidationError("inputs", "must be finite numbers");
    }
    for (double v : options->deflections_deg) {
      if (!std::isfinite(v)) throw CLI::ValidationError("deflections", "must be finite");
    }
    const int code = Run(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
