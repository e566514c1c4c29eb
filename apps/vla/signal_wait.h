// StopSignals: how long-running subcommands (`vla serve`, `vla ros2-sim`) wait for Ctrl-C.
//
// The constructor blocks SIGINT and SIGTERM in the calling thread; construct it before any
// thread starts, so that every thread inherits the mask and only wait() receives the signals
// (no handler runs on an arbitrary thread). The destructor unblocks them again.
#pragma once

#include <csignal>
#include <functional>

namespace vla::app {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // Blocks until SIGINT or SIGTERM arrives (returns its number) or, when `done` is given, until
  // `done()` returns true (returns 0); `done` is polled about every 100 ms and must not block.
  int wait(const std::function<bool()>& done = {});

  static const char* name(int signal);  // "SIGINT", "SIGTERM", "none" (0)

 private:
  sigset_t signals_;
};

}  // namespace vla::app
