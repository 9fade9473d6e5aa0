// `ttc batch SCENARIOS --out DIR`: every scenario of a scenario file solved by `ttc
// solve` run as a child process (this binary, /proc/self/exe), in DIR/ID/; the index
// DIR/index.json and DIR/index.csv rewritten after every scenario. Exit 0 when every
// scenario ran (whatever its status: the index says), 2 on a bad scenario file or
// options (nothing written), 130/143 when stopped by SIGINT/SIGTERM (the index holds
// what finished, the scenarios cut short marked interrupted).
//
// --backend slurm submits the same work as a Slurm job array, each task running
// `ttc batch SCENARIOS --out DIR --task K`, and gathers the index when the array is
// done (src/cli/batch_slurm.cc).
#include "src/cli/batch_command.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include "src/batch/batch_index.h"
#include "src/batch/scenario_file.h"
#include "src/cli/commands.h"
#include "src/io/atomic_file.h"
#include "src/solve/interrupt.h"

namespace ttc::cli {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool IsDirectory(const std::string& path) {
  struct stat s;
  return stat(path.c_str(), &s) == 0 && S_ISDIR(s.st_mode);
}
bool Exists(const std::string& path) {
  struct stat s;
  return stat(path.c_str(), &s) == 0;
}
void MakeDirectory(const std::string& path) {
  if (mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error("cannot create " + path);
}

// The last non-empty line of a log: `ttc solve`'s summary, or its error naming a field.
std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// A scenario's solve under way.
struct Launch {
  pid_t pid = -1;
  size_t scenario = 0;
  std::string warm_from;  // scenario id, "" for the guess
  Clock::time_point start;
};

}  // namespace

std::string ScenarioFolder(const std::string& out, const std::string& id) {
  return out + "/" + id;
}

// The scenario solved that is nearest to `scenario`, among `rows` with status ok and a
// solution file; "" if there is none.
std::string NearestSolved(const ScenarioSet& set, size_t scenario,
                          const std::vector<IndexRow>& rows, const std::string& out) {
  std::string best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const IndexRow& row : rows) {
    if (row.status != "ok" || row.id == set.scenarios[scenario].id) continue;
    if (!Exists(ScenarioFolder(out, row.id) + "/solution.json")) continue;
    for (const Scenario& s : set.scenarios) {
      if (s.id != row.id) continue;
      const double d = ScenarioDistance(set, set.scenarios[scenario], s);
      if (d < best_distance) {
        best_distance = d;
        best = s.id;
      }
    }
  }
  return best;
}

namespace {

// Writes DIR/ID/problem.json and starts `ttc solve` on it, its output in DIR/ID/log.txt.
Launch StartScenario(const BatchOptions& o, const ScenarioSet& set, size_t scenario,
                     const std::string& warm_from) {
  const Scenario& s = set.scenarios[scenario];
  const std::string folder = ScenarioFolder(o.out, s.id);
  MakeDirectory(folder);
  {
    AtomicFile problem(folder + "/problem.json");
    problem.stream() << MaterializeScenario(set, s).dump(2) << "\n";
    problem.Commit();
  }
  // A solution left by an earlier, interrupted run must not be read as this one's.
  std::remove((folder + "/solution.json").c_str());
  std::vector<std::string> args = {"ttc", "solve", folder + "/problem.json", "--out",
                                   folder};
  args.insert(args.end(), set.solve_options.begin(), set.solve_options.end());
  // One evaluation thread a solve unless the scenario file says otherwise: --jobs (and
  // a Slurm task's one CPU) count solves, not threads. The output is the same either way.
  const bool threads_given =
      std::any_of(set.solve_options.begin(), set.solve_options.end(),
                  [](const std::string& a) { return a.rfind("--threads", 0) == 0; });
  if (!threads_given) {
    args.push_back("--threads");
    args.push_back("1");
  }
  if (!warm_from.empty()) {
    args.push_back("--warm-start");
    args.push_back(ScenarioFolder(o.out, warm_from) + "/solution.json");
  }
  const std::string log = folder + "/log.txt";
  std::fflush(nullptr);
  Launch launch;
  launch.scenario = scenario;
  launch.warm_from = warm_from;
  launch.start = Clock::now();
  launch.pid = fork();
  if (launch.pid < 0) throw std::runtime_error("cannot start a process (fork failed)");
  if (launch.pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(o.self.c_str(), argv.data());
    std::fprintf(stderr, "ttc batch: cannot run %s\n", o.self.c_str());
    _exit(127);
  }
  return launch;
}

// The row of a finished solve, from its exit status, its solution file and its log.
IndexRow FinishScenario(const BatchOptions& o, const ScenarioSet& set,
                        const Launch& launch, int wait_status) {
  const Scenario& s = set.scenarios[launch.scenario];
  const std::string folder = ScenarioFolder(o.out, s.id);
  IndexRow row;
  row.id = s.id;
  row.set = s.set;
  row.warm_started_from = launch.warm_from;
  row.wall_time_s = SecondsSince(launch.start);
  if (WIFEXITED(wait_status)) {
    row.exit_code = WEXITSTATUS(wait_status);
  } else if (WIFSIGNALED(wait_status)) {
    row.exit_code = ExitCodeForSignal(WTERMSIG(wait_status));
  }
  row.message = LastLine(folder + "/log.txt");
  switch (row.exit_code) {
    case kExitOk:
      row.status = "ok";
      break;
    case kExitNotConverged:
      row.status = "infeasible";
      break;
    case kExitSigint:
    case kExitSigterm:
      row.status = "interrupted";
      break;
    default:
      row.status = "error";
  }
  if (WIFSIGNALED(wait_status) && row.status == "error")
    row.message = "killed by " + SignalName(WTERMSIG(wait_status));
  std::ifstream in(folder + "/solution.json");
  if (in) {
    try {
      const json solution = json::parse(in);
      row.v_tf = solution.at("objective").at("value").get<double>();
      row.feasible = solution.at("status").at("feasible").get<bool>();
      row.iterations = solution.at("status").at("solver_iterations").get<int>();
    } catch (const json::exception& e) {
      row.status = "error";
      row.message = folder + "/solution.json unreadable: " + e.what();
    }
  }
  return row;
}

// One line per finished scenario, with the time left at this run's pace.
void PrintProgress(const IndexRow& row, int done, int total, int remaining,
                   double solve_seconds, int solved_this_run, int jobs) {
  char v[48] = "";
  if (row.v_tf) std::snprintf(v, sizeof v, ", V(tf) %.4f m/s", *row.v_tf);
  std::string left;
  if (remaining > 0 && solved_this_run > 0) {
    const double seconds = solve_seconds / solved_this_run *
                           std::ceil(static_cast<double>(remaining) / jobs);
    char b[64];
    if (seconds < 120)
      std::snprintf(b, sizeof b, "; about %.0f s left", seconds);
    else
      std::snprintf(b, sizeof b, "; about %.1f min left", seconds / 60);
    left = b;
  }
  std::fprintf(stderr, "ttc batch: [%d/%d] %s %s%s, %.1f s%s%s\n", done, total,
               row.id.c_str(), row.status.c_str(), v, row.wall_time_s,
               row.warm_started_from.empty()
                   ? ""
                   : (" (warm from " + row.warm_started_from + ")").c_str(),
               left.c_str());
}

void WriteRowFile(const std::string& folder, const IndexRow& row) {
  AtomicFile file(folder + "/row.json");
  file.stream() << IndexJson("", 1, {row})["rows"][0].dump(1) << "\n";
  file.Commit();
}

// Waits for one of `running` to end (polling, so that a signal is noticed at once) and
// returns its index in `running` and its wait status; forwards the first SIGINT/SIGTERM
// to every child.
std::pair<size_t, int> WaitForOne(std::vector<Launch>& running, bool* forwarded) {
  while (true) {
    if (InterruptRequested() && !*forwarded) {
      for (const Launch& l : running) kill(l.pid, InterruptSignal());
      *forwarded = true;
    }
    for (size_t i = 0; i < running.size(); ++i) {
      int status = 0;
      const pid_t r = waitpid(running[i].pid, &status, WNOHANG);
      if (r == running[i].pid) return {i, status};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int RunTask(const BatchOptions& o, const ScenarioSet& set) {
  if (o.task < 0 || o.task >= static_cast<int>(set.scenarios.size())) {
    throw std::invalid_argument("--task " + std::to_string(o.task) + ": the file has " +
                                std::to_string(set.scenarios.size()) + " scenarios");
  }
  MakeDirectory(o.out);
  const ScopedInterruptHandler interrupt_handler;
  // The nearest scenario that another task has finished by now.
  std::string warm_from;
  if (o.warm_start) {
    std::vector<IndexRow> rows;
    for (const Scenario& s : set.scenarios) {
      const std::string row_file = ScenarioFolder(o.out, s.id) + "/row.json";
      std::ifstream in(row_file);
      if (!in) continue;
      try {
        const json r = json::parse(in);
        IndexRow row;
        row.id = s.id;
        row.status = r.at("status").get<std::string>();
        rows.push_back(row);
      } catch (const json::exception&) {
      }
    }
    warm_from = NearestSolved(set, o.task, rows, o.out);
  }
  std::vector<Launch> running = {StartScenario(o, set, o.task, warm_from)};
  bool forwarded = false;
  IndexRow row =
      FinishScenario(o, set, running[0], WaitForOne(running, &forwarded).second);
  if (!warm_from.empty() && row.status == "infeasible" && !InterruptRequested()) {
    running = {StartScenario(o, set, o.task, "")};
    row = FinishScenario(o, set, running[0], WaitForOne(running, &forwarded).second);
    row.message += " (the warm start from " + warm_from + " did not converge)";
  }
  WriteRowFile(ScenarioFolder(o.out, row.id), row);
  std::printf("%s %s %s\n", row.id.c_str(), row.status.c_str(), row.message.c_str());
  return InterruptRequested() ? ExitCodeForSignal(InterruptSignal()) : kExitOk;
}

int RunLocal(const BatchOptions& o, const ScenarioSet& set) {
  const int total = static_cast<int>(set.scenarios.size());
  std::vector<IndexRow> rows;  // in scenario order
  if (o.resume) {
    for (IndexRow& r : ReadIndex(o.out)) {
      for (const Scenario& s : set.scenarios)
        if (s.id == r.id && IsFinished(r)) rows.push_back(std::move(r));
    }
  } else if (Exists(o.out + "/index.json")) {
    throw std::invalid_argument("--out " + o.out +
                                " holds a batch already (index.json): add --resume to "
                                "finish it, or choose another folder");
  }
  MakeDirectory(o.out);
  std::deque<std::pair<size_t, bool>> queue;  // scenario, warm start allowed
  for (size_t i = 0; i < set.scenarios.size(); ++i) {
    bool done = false;
    for (const IndexRow& r : rows) done = done || r.id == set.scenarios[i].id;
    if (!done) queue.push_back({i, o.warm_start});
  }
  std::vector<std::string> fields;
  for (const ScenarioField& f : set.fields) fields.push_back(f.path);
  for (const Scenario& s : set.scenarios)
    for (const auto& [p, v] : s.set)
      if (std::find(fields.begin(), fields.end(), p) == fields.end()) fields.push_back(p);
  auto record = [&](IndexRow row) {
    rows.erase(std::remove_if(rows.begin(), rows.end(),
                              [&](const IndexRow& r) { return r.id == row.id; }),
               rows.end());
    rows.push_back(std::move(row));
    std::vector<IndexRow> ordered;
    for (const Scenario& s : set.scenarios)
      for (const IndexRow& r : rows)
        if (r.id == s.id) ordered.push_back(r);
    rows = ordered;
    WriteIndex(o.out, set.file, total, fields, rows);
  };
  WriteIndex(o.out, set.file, total, fields, rows);
  if (!rows.empty())
    std::fprintf(stderr, "ttc batch: %zu of %d scenarios finished already\n", rows.size(),
                 total);

  const ScopedInterruptHandler interrupt_handler;
  std::vector<Launch> running;
  bool forwarded = false;
  double solve_seconds = 0;
  int solved_this_run = 0;
  while (!queue.empty() || !running.empty()) {
    while (!InterruptRequested() && !queue.empty() &&
           static_cast<int>(running.size()) < o.jobs) {
      const auto [scenario, warm] = queue.front();
      queue.pop_front();
      const std::string from = warm ? NearestSolved(set, scenario, rows, o.out) : "";
      running.push_back(StartScenario(o, set, scenario, from));
    }
    if (running.empty()) break;  // interrupted before anything was left to wait for
    const auto [which, status] = WaitForOne(running, &forwarded);
    const Launch launch = running[which];
    running.erase(running.begin() + which);
    IndexRow row = FinishScenario(o, set, launch, status);
    // A warm start that did not converge is tried once more from the guess.
    if (!launch.warm_from.empty() && row.status == "infeasible" &&
        !InterruptRequested()) {
      std::fprintf(stderr,
                   "ttc batch: %s did not converge from %s's solution; again from the "
                   "guess\n",
                   row.id.c_str(), launch.warm_from.c_str());
      queue.push_front({launch.scenario, false});
      continue;
    }
    if (row.status == "ok" || row.status == "infeasible") {  // the pace of solves
      solve_seconds += row.wall_time_s;
      ++solved_this_run;
    }
    WriteRowFile(ScenarioFolder(o.out, row.id), row);
    record(row);
    int finished = 0;
    for (const IndexRow& r : rows) finished += r.status != "interrupted";
    PrintProgress(row, finished, total, static_cast<int>(queue.size() + running.size()),
                  solve_seconds, solved_this_run, o.jobs);
  }
  int counts[4] = {0, 0, 0, 0};
  for (const IndexRow& r : rows) {
    counts[0] += r.status == "ok";
    counts[1] += r.status == "infeasible";
    counts[2] += r.status == "error";
    counts[3] += r.status == "interrupted";
  }
  std::printf(
      "%d scenarios: %d ok, %d infeasible, %d error, %d interrupted, %d not run; "
      "wrote %s/index.json\n",
      total, counts[0], counts[1], counts[2], counts[3],
      total - static_cast<int>(rows.size()), o.out.c_str());
  return InterruptRequested() ? ExitCodeForSignal(InterruptSignal()) : kExitOk;
}

int Run(BatchOptions o) {
  // The children run this very binary, whatever the current folder or PATH.
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) throw std::runtime_error("cannot find this program (/proc/self/exe)");
  o.self.assign(self, n);
  ScenarioSet set;
  try {
    set = ReadScenarioFile(o.scenarios);
  } catch (const JsonFieldError& e) {
    std::cerr << "ttc batch: " << o.scenarios << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  if (o.task >= 0) return RunTask(o, set);
  if (o.backend == "slurm") return RunSlurm(o, set);
  return RunLocal(o, set);
}

}  // namespace

void RegisterBatchCommand(CLI::App& app) {
  auto options = std::make_shared<BatchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Solve every scenario of a scenario file (ttc-scenarios/1), one `ttc solve` "
      "each, with an index of the results");
  cmd->add_option("scenarios", options->scenarios, "scenario file")->required();
  cmd->add_option("--out", options->out,
                  "batch folder: DIR/ID/ per scenario, DIR/index.*")
      ->required();
  cmd->add_option("--jobs", options->jobs, "scenarios solved at once (default 1)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag(
      "--resume", options->resume,
      "keep the scenarios DIR/index.json lists as finished (ok, infeasible, bad "
      "input) and solve the others");
  cmd->add_flag("--warm-start", options->warm_start,
                "start each scenario from the nearest one solved already (distance in "
                "the dispersed fields, each over its spread) instead of the guess; one "
                "that does not converge so is solved again from the guess");
  cmd->add_option("--backend", options->backend,
                  "local: child processes here (default); slurm: a job array")
      ->check(CLI::IsMember({"local", "slurm"}));
  cmd->add_option("--task", options->task,
                  "solve only scenario K (0-based) into DIR/ID/ and its row.json: what a "
                  "Slurm array task runs")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--partition", options->partition, "slurm: the partition");
  cmd->add_option("--time-limit", options->time_limit,
                  "slurm: each task's time limit (sbatch --time, e.g. 10:00)");
  cmd->add_option("--array-concurrency", options->concurrency,
                  "slurm: tasks running at once (the %M of --array; default --jobs)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--sbatch-arg", options->sbatch_args,
                  "slurm: one more sbatch argument (repeatable)")
      ->allow_extra_args(false);
  cmd->final_callback([options]() {
    int code;
    try {
      code = Run(*options);
    } catch (const std::invalid_argument& e) {
      std::cerr << "ttc batch: " << e.what() << "\n";
      code = kExitBadInput;
    } catch (const std::runtime_error& e) {
      std::cerr << "ttc batch: " << e.what() << "\n";
      code = kExitBadInput;
    }
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
