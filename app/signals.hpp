// SIGINT and SIGTERM ask a run (or an ensemble's runs) to checkpoint and stop; a second one kills
// (SA_RESETHAND). The handler only records the signal; the step loops poll it.
#pragma once

#include <csignal>

namespace flowarrest::app {

// The signal received while a SignalGuard was alive (0: none).
int received_signal();

class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace flowarrest::app
