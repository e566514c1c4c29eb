#include "vla/train/augment.h"

#include <algorithm>
#include <cmath>

namespace vla::train {

Image augment_image(const Image& in, const AugmentConfig& c, Rng& rng) {
  if (in.empty() || !c.any()) return in;
  Image out = in;
  const int ch = in.channels;
  if (c.shift_px > 0) {
    const auto dx = static_cast<int>(rng.uniform_int(-c.shift_px, c.shift_px));
    const auto dy = static_cast<int>(rng.uniform_int(-c.shift_px, c.shift_px));
    for (int y = 0; y < in.height; ++y) {
      const int sy = std::clamp(y - dy, 0, in.height - 1);
      for (int x = 0; x < in.width; ++x) {
        const int sx = std::clamp(x - dx, 0, in.width - 1);
        for (int k = 0; k < ch; ++k) out.at(x, y, k) = in.at(sx, sy, k);
      }
    }
  }
  // Draw all three factors even when unused so enabling one never shifts the others' stream.
  const double b = 1.0 + rng.uniform(-c.brightness, c.brightness);
  const double k_contrast = 1.0 + rng.uniform(-c.contrast, c.contrast);
  const double s = 1.0 + rng.uniform(-c.saturation, c.saturation);
  if (c.brightness == 0 && c.contrast == 0 && c.saturation == 0) return out;
  const int colour = std::min(ch, 3);
  const std::size_t n = static_cast<std::size_t>(in.width) * in.height;
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < colour; ++k) mean += out.pixels[i * ch + k];
  }
  mean = mean * b / static_cast<double>(n * colour);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* px = &out.pixels[i * ch];
    double v[3] = {0, 0, 0};
    for (int k = 0; k < colour; ++k) v[k] = px[k] * b;
    for (int k = 0; k < colour; ++k) v[k] = mean + (v[k] - mean) * k_contrast;
    if (colour == 3) {
      const double grey = 0.299 * v[0] + 0.587 * v[1] + 0.114 * v[2];
      for (int k = 0; k < 3; ++k) v[k] = grey + (v[k] - grey) * s;
    }
    for (int k = 0; k < colour; ++k) {
      px[k] = static_cast<std::uint8_t>(std::clamp(std::lround(v[k]), 0L, 255L));
    }
  }
  return out;
}

Image mirror_image(const Image& in) {
  Image out = in;
  const int ch = in.channels;
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      for (int k = 0; k < ch; ++k) out.at(in.width - 1 - x, y, k) = in.at(x, y, k);
    }
  }
  return out;
}

}  // namespace vla::train
