#include "vla/train/rl/gae.h"

#include <string>

#include "vla/core/error.h"

namespace vla::train::rl {
namespace {

template <class T>
void require_size(const std::vector<T>& v, std::size_t n, const char* name) {
  if (v.size() != n) {
    throw_invalid_argument(std::string("compute_gae: ") + name + " has " +
                           std::to_string(v.size()) + " entries, expected " + std::to_string(n));
  }
}

}  // namespace

GaeOutput compute_gae(const GaeInput& in, double gamma, double lam) {
  if (in.steps < 0 || in.envs < 0) throw_invalid_argument("compute_gae: negative T or N");
  const std::size_t T = static_cast<std::size_t>(in.steps), N = static_cast<std::size_t>(in.envs);
  require_size(in.rewards, T * N, "rewards");
  require_size(in.values, T * N, "values");
  require_size(in.terminated, T * N, "terminated");
  require_size(in.truncated, T * N, "truncated");
  require_size(in.final_values, T * N, "final_values");
  require_size(in.last_values, N, "last_values");

  GaeOutput out;
  out.advantages.assign(T * N, 0.0f);
  out.returns.assign(T * N, 0.0f);
  for (std::size_t e = 0; e < N; ++e) {
    double running = 0;  // A_{t+1}; double so long rollouts do not accumulate float rounding
    for (std::size_t t = T; t-- > 0;) {
      const std::size_t i = t * N + e;
      const bool ended = in.terminated[i] || in.truncated[i];
      double next = t + 1 < T ? in.values[i + N] : in.last_values[e];
      if (in.terminated[i]) {
        next = 0;
      } else if (in.truncated[i]) {
        next = in.final_values[i];
      }
      const double delta = in.rewards[i] + gamma * next - in.values[i];
      running = delta + (ended ? 0.0 : gamma * lam * running);
      out.advantages[i] = static_cast<float>(running);
      out.returns[i] = static_cast<float>(running + in.values[i]);
    }
  }
  return out;
}

}  // namespace vla::train::rl
