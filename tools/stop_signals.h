#pragma once

// SIGINT and SIGTERM as a request to stop, for commands that run worker processes: while a
// StopSignals lives, either signal only sets a flag that the command polls (its workers, in
// process groups of their own, are stopped by it) instead of ending the process; the handlers
// before it are back when it goes, on any path out.

#include <signal.h>

#include <csignal>

namespace pomona {

class StopSignals {
 public:
  StopSignals() {
    Flag() = 0;
    struct sigaction act {};
    act.sa_handler = [](int) { Flag() = 1; };
    sigaction(SIGINT, &act, &old_int_);
    sigaction(SIGTERM, &act, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  static bool Requested() { return Flag() != 0; }

 private:
  static volatile std::sig_atomic_t& Flag() {
    static volatile std::sig_atomic_t flag = 0;
    return flag;
  }
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace pomona
