#include "vla/eval/wilson_interval.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vla/core/error.h"

namespace vla::eval {

Interval wilson_interval(long long successes, long long n, double z) {
  if (n < 0 || successes < 0 || successes > n) {
    throw_invalid_argument("wilson_interval: need 0 <= successes <= n, got " +
                           std::to_string(successes) + " of " + std::to_string(n));
  }
  if (!(z > 0.0)) throw_invalid_argument("wilson_interval: z must be > 0");
  if (n == 0) return {};
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn;
  const double z2 = z * z, denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // At 0/n and n/n the bound is exactly 0 or 1; rounding would leave 1e-15 there.
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half),
          successes == n ? 1.0 : std::min(1.0, centre + half)};
}

}  // namespace vla::eval
