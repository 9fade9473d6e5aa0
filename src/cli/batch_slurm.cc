// `ttc batch --backend slurm`: the scenarios as one Slurm job array. DIR/slurm/array.sh
// runs `ttc batch SCENARIOS --out DIR --task $SLURM_ARRAY_TASK_ID` (each task writes its
// scenario's folder and DIR/ID/row.json); `sbatch --wait` returns when every task has
// ended; the index is then gathered from the row files, a task without one marked with
// what Slurm says happened to it (sacct, or the task's output when accounting is off).
// Only sbatch, sacct and scancel are run: the solver knows nothing of Slurm.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "src/cli/batch_command.h"
#include "src/cli/commands.h"
#include "src/io/atomic_file.h"
#include "src/solve/interrupt.h"

namespace ttc::cli {
namespace {

using nlohmann::json;

std::string Absolute(const std::string& path) {
  char resolved[PATH_MAX];
  if (realpath(path.c_str(), resolved) == nullptr)
    throw std::runtime_error("cannot resolve " + path);
  return resolved;
}

// For the script: a single-quoted shell word.
std::string ShellWord(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Starts a command, its stdout to a file; its stderr too if `quiet`, else inherited.
pid_t Start(const std::vector<std::string>& args, const std::string& stdout_file,
            bool quiet = false) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + args[0] + " (fork failed)");
  if (pid == 0) {
    const int fd = open(stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      if (quiet) dup2(fd, STDERR_FILENO);
      close(fd);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "ttc batch: cannot run %s\n", args[0].c_str());
    _exit(127);
  }
  return pid;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a command to its end; its exit code (127 if it could not run) and its stdout.
std::pair<int, std::string> Capture(const std::vector<std::string>& args,
                                    const std::string& scratch) {
  const pid_t pid = Start(args, scratch, /*quiet=*/true);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, ReadAll(scratch)};
}

// What Slurm says became of a task that left no row: its state from sacct (when
// accounting is on), else what slurmstepd wrote into the task's output.
std::string SlurmFate(const std::string& job, int task, const std::string& slurm_dir) {
  const auto [code, text] =
      Capture({"sacct", "-n", "-P", "-X", "-j", job + "_" + std::to_string(task), "-o",
               "State,ExitCode"},
              slurm_dir + "/sacct.out");
  // Without accounting, sacct exits 1 ("accounting storage is disabled").
  std::string state = text.substr(0, text.find('\n'));
  if (code == 0 && !state.empty()) return "slurm: " + state;
  const std::string output =
      ReadAll(slurm_dir + "/task-" + std::to_string(task) + ".out");
  if (output.find("DUE TO TIME LIMIT") != std::string::npos) return "slurm: TIMEOUT";
  if (output.find("CANCELLED") != std::string::npos) return "slurm: CANCELLED";
  if (output.find("oom") != std::string::npos) return "slurm: OUT_OF_MEMORY";
  return "slurm: the task left no result (it failed to start or was killed; see " +
         slurm_dir + "/task-" + std::to_string(task) + ".out)";
}

}  // namespace

int RunSlurm(const BatchOptions& o, const ScenarioSet& set) {
  const int total = static_cast<int>(set.scenarios.size());
  struct stat st;
  std::vector<IndexRow> kept;
  if (o.resume) {
    for (IndexRow& r : ReadIndex(o.out))
      if (IsFinished(r)) kept.push_back(std::move(r));
  } else if (stat((o.out + "/index.json").c_str(), &st) == 0) {
    throw std::invalid_argument("--out " + o.out +
                                " holds a batch already (index.json): add --resume to "
                                "finish it, or choose another folder");
  }
  // No cluster to submit to: say so before anything is written.
  if (Capture({"sinfo", "-h"}, "/dev/null").first != 0) {
    throw std::runtime_error(
        "no Slurm cluster answers (sinfo failed; scripts/slurm-local.sh start for a "
        "local "
        "one, or set SLURM_CONF)");
  }
  if (mkdir(o.out.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error("cannot create " + o.out);
  const std::string out = Absolute(o.out);
  const std::string slurm_dir = out + "/slurm";
  if (mkdir(slurm_dir.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error("cannot create " + slurm_dir);

  std::vector<int> tasks;
  std::string array;
  for (int k = 0; k < total; ++k) {
    bool done = false;
    for (const IndexRow& r : kept) done = done || r.id == set.scenarios[k].id;
    if (done) continue;
    // A row file from an earlier submission must not pass for this one's.
    std::remove((ScenarioFolder(out, set.scenarios[k].id) + "/row.json").c_str());
    tasks.push_back(k);
    array += (array.empty() ? "" : ",") + std::to_string(k);
  }
  std::vector<std::string> fields;
  for (const ScenarioField& f : set.fields) fields.push_back(f.path);
  if (tasks.empty()) {
    WriteIndex(out, set.file, total, fields, kept);
    std::printf("%d scenarios finished already; wrote %s/index.json\n", total,
                out.c_str());
    return kExitOk;
  }
  const std::string script = slurm_dir + "/array.sh";
  {
    AtomicFile file(script);
    file.stream() << "#!/bin/sh\n"
                  << "#SBATCH --job-name=ttc-batch\n"
                  << "#SBATCH --output=" << slurm_dir << "/task-%a.out\n"
                  << "exec " << ShellWord(o.self) << " batch "
                  << ShellWord(Absolute(set.file)) << " --out " << ShellWord(out)
                  << " --task \"$SLURM_ARRAY_TASK_ID\""
                  << (o.warm_start ? " --warm-start" : "") << "\n";
    file.Commit();
  }
  chmod(script.c_str(), 0755);
  const int concurrency = o.concurrency > 0 ? o.concurrency : o.jobs;
  std::vector<std::string> sbatch = {
      "sbatch", "--parsable", "--wait",
      "--array=" + array + "%" + std::to_string(concurrency)};
  if (!o.partition.empty()) sbatch.push_back("--partition=" + o.partition);
  if (!o.time_limit.empty()) sbatch.push_back("--time=" + o.time_limit);
  sbatch.insert(sbatch.end(), o.sbatch_args.begin(), o.sbatch_args.end());
  sbatch.push_back(script);

  const ScopedInterruptHandler interrupt_handler;
  const std::string sbatch_out = slurm_dir + "/sbatch.out";
  const pid_t pid = Start(sbatch, sbatch_out);
  std::fprintf(stderr, "ttc batch: submitted %zu tasks (%s)\n", tasks.size(),
               script.c_str());
  std::string job;
  bool cancelled = false;
  int status = 0;
  std::vector<bool> reported(tasks.size(), false);
  int done = 0;
  double solve_seconds = 0;
  while (true) {
    if (job.empty()) {
      const std::string text = ReadAll(sbatch_out);
      if (text.find('\n') != std::string::npos) {
        job = text.substr(0, text.find_first_of(";\n"));
        std::fprintf(stderr, "ttc batch: Slurm job %s\n", job.c_str());
      }
    }
    if (InterruptRequested() && !cancelled && !job.empty()) {
      // scancel sends SIGTERM to the tasks: each saves its point and writes its row.
      Capture({"scancel", job}, slurm_dir + "/scancel.out");
      cancelled = true;
    }
    // A progress line per task that has written its row, as the local backend's.
    for (size_t i = 0; i < tasks.size(); ++i) {
      if (reported[i]) continue;
      const std::string id = set.scenarios[tasks[i]].id;
      std::ifstream in(ScenarioFolder(out, id) + "/row.json");
      if (!in) continue;
      try {
        const json r = json::parse(in);
        reported[i] = true;
        ++done;
        solve_seconds += r.at("wall_time_s").get<double>();
        const int left = static_cast<int>(tasks.size()) - done;
        char v[48] = "", eta[64] = "";
        if (!r.at("v_tf").is_null())
          std::snprintf(v, sizeof v, ", V(tf) %.4f m/s", r.at("v_tf").get<double>());
        if (left > 0) {
          std::snprintf(eta, sizeof eta, "; about %.0f s of solving left",
                        solve_seconds / done * std::ceil(double(left) / concurrency));
        }
        std::fprintf(stderr, "ttc batch: [%d/%zu] %s %s%s, %.1f s%s\n", done,
                     tasks.size(), id.c_str(), r.at("status").get<std::string>().c_str(),
                     v, r.at("wall_time_s").get<double>(), eta);
      } catch (const json::exception&) {
        // being written by another process (a rename makes that rare): next round
      }
    }
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (job.empty()) {
    job = ReadAll(sbatch_out);
    job = job.substr(0, job.find_first_of(";\n"));
  }
  if (job.empty()) {
    throw std::runtime_error(
        "sbatch did not submit the array (exit " +
        std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
        "; is Slurm running? scripts/slurm-local.sh start)");
  }

  std::vector<IndexRow> rows;
  for (int k = 0; k < total; ++k) {
    const Scenario& s = set.scenarios[k];
    bool is_kept = false;
    for (const IndexRow& r : kept) {
      if (r.id == s.id) {
        rows.push_back(r);
        is_kept = true;
      }
    }
    if (is_kept) continue;
    IndexRow row;
    row.id = s.id;
    row.set = s.set;
    std::ifstream in(ScenarioFolder(out, s.id) + "/row.json");
    bool have_row = false;
    if (in) {
      try {
        ReadRowResult(json::parse(in), &row);
        have_row = true;
      } catch (const json::exception&) {
      }
    }
    if (!have_row) {
      row.status = "error";
      row.exit_code = -1;
      row.message = SlurmFate(job, k, slurm_dir);
    } else if (row.status == "interrupted") {
      row.message = SlurmFate(job, k, slurm_dir) + "; " + row.message;
    }
    rows.push_back(row);
  }
  for (const Scenario& s : set.scenarios)
    for (const auto& [p, v] : s.set)
      if (std::find(fields.begin(), fields.end(), p) == fields.end()) fields.push_back(p);
  WriteIndex(out, set.file, total, fields, rows);
  int ok = 0;
  for (const IndexRow& r : rows) ok += r.status == "ok";
  std::printf("%d scenarios through Slurm job %s: %d ok; wrote %s/index.json\n", total,
              job.c_str(), ok, out.c_str());
  return InterruptRequested() ? ExitCodeForSignal(InterruptSignal()) : kExitOk;
}

}  // namespace ttc::cli
