#include "src/solve/interrupt.h"

#include <atomic>
#include <stdexcept>

namespace ttc {
namespace {

// Lock-free, so that the handler may write it (async-signal-safe) and the solver's
// threads may read it.
std::atomic<int> g_signal{0};
std::atomic<bool> g_installed{false};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void RecordSignal(int signal) {
  int none = 0;
  g_signal.compare_exchange_strong(none, signal);
}

}  // namespace

ScopedInterruptHandler::ScopedInterruptHandler() {
  if (g_installed.exchange(true)) {
    throw std::logic_error("ScopedInterruptHandler: one at a time");
  }
  g_signal = 0;
  struct sigaction action = {};
  action.sa_handler = RecordSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // a write or read under way is not cut short
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

ScopedInterruptHandler::~ScopedInterruptHandler() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
  g_installed = false;
}

int InterruptSignal() { return g_signal.load(); }

std::string SignalName(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

}  // namespace ttc
