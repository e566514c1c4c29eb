#include "vla/serve/depth_colour.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "vla/core/error.h"

namespace vla::serve {
namespace {

// A perceptually ordered ramp (dark red → orange → yellow → cyan → blue), linearly
// interpolated: enough to tell near from far, with no lookup table to ship.
constexpr std::array<std::array<double, 3>, 5> kRamp = {{
    {180, 30, 30},
    {245, 140, 30},
    {240, 230, 60},
    {60, 200, 220},
    {40, 60, 170},
}};

std::array<std::uint8_t, 3> ramp(double u) {
  u = std::clamp(u, 0.0, 1.0) * (kRamp.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(u), kRamp.size() - 2);
  const double f = u - static_cast<double>(i);
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<std::uint8_t>(std::lround(kRamp[i][c] * (1 - f) + kRamp[i + 1][c] * f));
  }
  return rgb;
}

}  // namespace

ColouredDepth colour_map_depth(const std::vector<std::uint16_t>& depth_mm, int width, int height) {
  if (width <= 0 || height <= 0 ||
      depth_mm.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw_invalid_argument("depth frame has " + std::to_string(depth_mm.size()) + " values, not " +
                           std::to_string(width) + " x " + std::to_string(height));
  }
  ColouredDepth out;
  out.image = Image(width, height, 3);
  std::uint16_t lo = UINT16_MAX, hi = 0;
  for (std::uint16_t d : depth_mm) {
    if (d == 0) continue;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  if (hi == 0) return out;  // no valid reading: all black
  out.min_mm = lo;
  out.max_mm = hi;
  const double span = hi > lo ? static_cast<double>(hi - lo) : 1.0;
  for (std::size_t i = 0; i < depth_mm.size(); ++i) {
    if (depth_mm[i] == 0) continue;
    const auto rgb = ramp((depth_mm[i] - lo) / span);
    std::copy(rgb.begin(), rgb.end(),
              out.image.pixels.begin() + static_cast<std::ptrdiff_t>(3 * i));
  }
  return out;
}

}  // namespace vla::serve
