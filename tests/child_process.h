// Running the ttc binary (TTC_BINARY) as a child process in the tests that drive it as a
// user would: start it with its output in a log, wait for its exit code.
#ifndef TTC_TESTS_CHILD_PROCESS_H_
#define TTC_TESTS_CHILD_PROCESS_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace ttc::testing_process {

// Starts ttc with `args`, its stdout and stderr into `log`.
inline pid_t StartTtc(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (std::freopen(log.c_str(), "w", stdout) == nullptr) _exit(126);
    dup2(fileno(stdout), STDERR_FILENO);
    std::vector<char*> argv = {const_cast<char*>(TTC_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(TTC_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

// Its exit code, or 128 + the signal that ended it.
inline int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace ttc::testing_process

#endif  // TTC_TESTS_CHILD_PROCESS_H_
