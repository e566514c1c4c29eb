#include "vla/train/distributed_env.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "vla/core/error.h"

namespace vla::train {
namespace {

std::optional<std::string> env(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr) return std::nullopt;
  return std::string(v);
}

// The integer in variable `name`, within [lo, hi]; `fallback` when unset.
int env_int(const char* name, int fallback, long lo, long hi, const std::string& range) {
  const auto text = env(name);
  if (!text) return fallback;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
    throw_bad_config("environment variable " + std::string(name) + "='" + *text +
                     "': expected an integer " + range);
  }
  return static_cast<int>(v);
}

// VLA_DIST_DELAY_MS in nanoseconds; zero when unset.
std::chrono::nanoseconds env_delay() {
  const auto text = env("VLA_DIST_DELAY_MS");
  if (!text) return std::chrono::nanoseconds(0);
  char* end = nullptr;
  const double ms = std::strtod(text->c_str(), &end);
  // A day at most (--dist-timeout's own bound), far from overflowing the nanoseconds.
  if (text->empty() || *end != '\0' || !std::isfinite(ms) || ms < 0 || ms > 86400e3) {
    throw_bad_config("environment variable VLA_DIST_DELAY_MS='" + *text +
                     "': expected a finite number of milliseconds >= 0 (a simulated network "
                     "latency per collective, docs/distributed.md)");
  }
  return std::chrono::nanoseconds(std::llround(ms * 1e6));
}

}  // namespace

DistributedEnv read_distributed_env() {
  DistributedEnv e;
  e.collective_delay = env_delay();
  e.world_size = env_int("WORLD_SIZE", 1, 1, 1 << 20, ">= 1");
  e.rank = env_int("RANK", 0, 0, 1 << 20, ">= 0");
  e.local_rank = env_int("LOCAL_RANK", e.rank, 0, 1 << 20, ">= 0");
  if (e.rank >= e.world_size) {
    throw_bad_config("environment variable RANK=" + std::to_string(e.rank) +
                     ": must be below WORLD_SIZE=" + std::to_string(e.world_size));
  }
  if (!e.distributed()) return e;
  // torchrun always sets these two; without them a rank cannot find rank 0.
  e.master_addr = env("MASTER_ADDR").value_or("");
  if (e.master_addr.empty()) {
    throw_bad_config("environment variable MASTER_ADDR is not set: WORLD_SIZE=" +
                     std::to_string(e.world_size) + " needs the host of rank 0");
  }
  if (!env("MASTER_PORT")) {
    throw_bad_config("environment variable MASTER_PORT is not set: WORLD_SIZE=" +
                     std::to_string(e.world_size) + " needs the port of rank 0's store");
  }
  e.master_port = env_int("MASTER_PORT", 0, 1, 65535, "in 1..65535");
  return e;
}

}  // namespace vla::train
