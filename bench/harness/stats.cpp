#include "harness/stats.h"

#include <algorithm>
#include <numeric>

namespace vla::bench {

Latency summarize(std::vector<double> ms) {
  Latency out;
  if (ms.empty()) return out;
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) {
    return ms[static_cast<std::size_t>(q * static_cast<double>(ms.size() - 1))];
  };
  out.p50_ms = at(0.50);
  out.p99_ms = at(0.99);
  out.min_ms = ms.front();
  out.mean_ms = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  out.n = static_cast<int>(ms.size());
  return out;
}

}  // namespace vla::bench
