// Each subcommand of `ttc` registers itself on the top-level CLI11 app.
#ifndef TTC_SRC_CLI_COMMANDS_H_
#define TTC_SRC_CLI_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace ttc::cli {

void RegisterAeroCommand(CLI::App& app);
void RegisterTrimCommand(CLI::App& app);
void RegisterSizeCommand(CLI::App& app);
void RegisterSolveCommand(CLI::App& app);
void RegisterVerifyCommand(CLI::App& app);
void RegisterPlotCommand(CLI::App& app);
void RegisterBatchCommand(CLI::App& app);

// Exit codes shared by all subcommands.
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitNotConverged = 3;
// A solve ended by a signal exits as a shell reports a process killed by it, after
// writing the point reached: 130 for SIGINT, 143 for SIGTERM.
constexpr int kExitSigint = 130;
constexpr int kExitSigterm = 143;
constexpr int ExitCodeForSignal(int signal) { return 128 + signal; }

}  // namespace ttc::cli

#endif  // TTC_SRC_CLI_COMMANDS_H_
