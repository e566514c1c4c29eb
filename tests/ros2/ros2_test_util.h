// Helpers shared by the ros2 suites: a random DDS domain per test (so parallel ctest runs never
// see each other's traffic), polling with a deadline, and the process's resident memory.
#pragma once

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

namespace vla::ros2::testing {

// In [110, 199]: clear of 0 (ROS 2's default) and the low ids people pick by hand.
inline int random_domain() {
  std::random_device rd;
  std::mt19937 gen(rd() ^ static_cast<unsigned>(::getpid()));
  return std::uniform_int_distribution<int>(110, 199)(gen);
}

// Polls `done` every 2 ms until it holds or `timeout_s` passes; returns its last value.
inline bool eventually(const std::function<bool()>& done, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

inline long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * ::sysconf(_SC_PAGESIZE);
}

}  // namespace vla::ros2::testing
