// SIGINT and SIGTERM during a long computation: the handler only records the signal,
// and the computation polls InterruptRequested() at points where it can stop with a
// consistent state (each solver iteration), so that it can save its work and exit.
#ifndef TTC_SRC_SOLVE_INTERRUPT_H_
#define TTC_SRC_SOLVE_INTERRUPT_H_

#include <csignal>
#include <string>

namespace ttc {

// While alive, SIGINT and SIGTERM set a flag instead of ending the process; the
// previous handlers come back on destruction. One at a time per process. A second
// signal while the first is being handled is recorded as nothing more: the work is being
// saved, and SIGKILL is still there for a process that must go at once.
class ScopedInterruptHandler {
 public:
  ScopedInterruptHandler();
  ~ScopedInterruptHandler();
  ScopedInterruptHandler(const ScopedInterruptHandler&) = delete;
  ScopedInterruptHandler& operator=(const ScopedInterruptHandler&) = delete;

 private:
  struct sigaction previous_int_, previous_term_;
};

// The first signal received since the handler was installed, or 0.
int InterruptSignal();
inline bool InterruptRequested() { return InterruptSignal() != 0; }

// "SIGINT", "SIGTERM", or "signal N".
std::string SignalName(int signal);

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_INTERRUPT_H_
