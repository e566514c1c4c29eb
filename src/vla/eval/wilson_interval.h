// The Wilson score interval for a binomial proportion (success rates of closed-loop episodes).
// Unlike the normal approximation it stays inside [0, 1] and is sensible at 0/n and n/n, which
// is where a good policy's success rate lives.
#pragma once

namespace vla::eval {

struct Interval {
  double lo = 0.0, hi = 1.0;
};

// successes of n trials; z = 1.959964 gives the 95% interval. n == 0 gives [0, 1]. Throws
// vla::Error (invalid argument) when successes > n or z <= 0.
Interval wilson_interval(long long successes, long long n, double z = 1.959963984540054);

}  // namespace vla::eval
