#pragma once
// Ctrl-C / SIGTERM for the long-running commands (record, base drive, base record).
#include <signal.h>

#include <ctime>

namespace tnr::tools {

// SIGINT and SIGTERM are blocked while a command runs and polled between reads, so no handler and
// no global flag are needed: a stop request is noticed within one kPollPeriod and the command
// finishes cleanly (a file closed, the base stopped). The previous signal mask comes back on destruction.
class StopSignals {
 public:
  StopSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &previous_);
  }
  ~StopSignals() {
    while (requested()) {
    }  // consume what arrived after the last poll: the command has ended anyway
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  bool requested() {
    const timespec now{0, 0};
    return sigtimedwait(&set_, nullptr, &now) > 0;
  }

 private:
  sigset_t set_{};
  sigset_t previous_{};
};

}  // namespace tnr::tools
