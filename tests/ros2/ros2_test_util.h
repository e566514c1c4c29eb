// Helpers shared by the ros2 suites: a DDS domain of its own per test process (so parallel ctest
// runs never see each other's traffic), polling with a deadline, and the process's resident memory.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

namespace vla::ros2::testing {

// A DDS domain in [110, 199] (clear of 0, ROS 2's default, and the low ids people pick by hand)
// that no other process on this machine holds. A random pick alone is not enough: ctest -j runs
// about thirty ros2 tests two at a time, and with 90 ids some pair collided in roughly one run in
// five (CI saw a bridge take another test's trajectories). So each id is claimed with an
// exclusive flock on /tmp/libvla-test-dds-<id>.lock, held until the process exits (the lock dies
// with it, even on a crash). The random start only spreads the claims.
inline int claim_domain() {
  constexpr int kFirst = 110, kCount = 90;
  std::random_device rd;
  std::mt19937 gen(rd() ^ static_cast<unsigned>(::getpid()));
  const int start = std::uniform_int_distribution<int>(0, kCount - 1)(gen);
  for (int i = 0; i < kCount; ++i) {
    const int domain = kFirst + (start + i) % kCount;
    const std::string path = "/tmp/libvla-test-dds-" + std::to_string(domain) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;  // fd stays open: the claim
    ::close(fd);
  }
  throw std::runtime_error("claim_domain: all 90 test DDS domains are claimed by other processes");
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
