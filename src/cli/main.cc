// ttc: two-timescale collocation for 6DOF trajectory optimization.
#include <glog/logging.h>

#include <CLI/CLI.hpp>

#include "src/cli/commands.h"

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_ERROR;  // Ceres' per-step warnings are not for users
  CLI::App app{"ttc: two-timescale Gauss-Lobatto collocation of the HL-20 6DOF problem"};
  app.require_subcommand(1);
  ttc::cli::RegisterAeroCommand(app);
  ttc::cli::RegisterTrimCommand(app);
  ttc::cli::RegisterSizeCommand(app);
  ttc::cli::RegisterSolveCommand(app);
  ttc::cli::RegisterVerifyCommand(app);
  ttc::cli::RegisterPlotCommand(app);
  ttc::cli::RegisterBatchCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command ran and failed; it printed why
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : ttc::cli::kExitBadInput;
  }
  return ttc::cli::kExitOk;
}
