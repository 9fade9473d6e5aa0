// `ttc batch`'s pieces shared by its local and Slurm backends.
#ifndef TTC_SRC_CLI_BATCH_COMMAND_H_
#define TTC_SRC_CLI_BATCH_COMMAND_H_

#include <string>
#include <vector>

#include "src/batch/batch_index.h"
#include "src/batch/scenario_file.h"

namespace ttc::cli {

struct BatchOptions {
  std::string scenarios;
  std::string out;
  int jobs = 1;
  bool resume = false;
  bool warm_start = false;
  std::string backend = "local";
  int task = -1;  // >= 0: solve only this scenario (a Slurm array task)
  // Slurm backend.
  std::string partition;
  std::string time_limit;
  int concurrency = 0;  // 0: jobs
  std::vector<std::string> sbatch_args;
  std::string self;  // this binary's path
};

std::string ScenarioFolder(const std::string& out, const std::string& id);

// The id of the scenario nearest to set.scenarios[scenario] among `rows` that are ok
// and have a solution file in `out`; "" if none.
std::string NearestSolved(const ScenarioSet& set, size_t scenario,
                          const std::vector<IndexRow>& rows, const std::string& out);

// --backend slurm: submits the array, waits, gathers DIR/index.*. Returns the exit code.
int RunSlurm(const BatchOptions& o, const ScenarioSet& set);

}  // namespace ttc::cli

#endif  // TTC_SRC_CLI_BATCH_COMMAND_H_
