#include "signal_wait.h"

#include <pthread.h>

#include <ctime>

namespace vla::app {

StopSignals::StopSignals() {
  sigemptyset(&signals_);
  sigaddset(&signals_, SIGINT);
  sigaddset(&signals_, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
}

StopSignals::~StopSignals() {
  pthread_sigmask(SIG_UNBLOCK, &signals_, nullptr);
}

int StopSignals::wait(const std::function<bool()>& done) {
  if (!done) {
    int signal = 0;
    sigwait(&signals_, &signal);
    return signal;
  }
  for (;;) {
    if (done()) return 0;
    timespec poll{0, 100000000};
    const int signal = sigtimedwait(&signals_, nullptr, &poll);
    if (signal > 0) return signal;
  }
}

const char* StopSignals::name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "none";
}

}  // namespace vla::app
