#include "vla/audio/fft.h"

#include <cmath>
#include <string>

#include "vla/audio/dsp.h"
#include "vla/core/error.h"

namespace vla::audio::dsp {

PowerSpectrum::PowerSpectrum(int n) : n_(n), pow2_(n >= 2 && (n & (n - 1)) == 0) {
  if (n < 2) throw_invalid_argument("audio: FFT size must be >= 2, got " + std::to_string(n));
  twiddle_.resize(n);
  for (int k = 0; k < n; ++k) twiddle_[k] = std::polar(1.0, -2.0 * kPi * k / n);
  if (pow2_) {
    bitrev_.resize(n);
    int bits = 0;
    while ((1 << bits) < n) ++bits;
    for (int i = 0; i < n; ++i) {
      int r = 0;
      for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1) << (bits - 1 - b);
      bitrev_[i] = r;
    }
  }
  work_.resize(n);
}

void PowerSpectrum::compute(const float* frame, std::vector<float>& out) {
  const int half = n_ / 2;
  out.assign(half + 1, 0.0f);
  if (pow2_) {
    // Iterative radix-2 decimation in time.
    for (int i = 0; i < n_; ++i) work_[bitrev_[i]] = frame[i];
    for (int len = 2; len <= n_; len <<= 1) {
      const int step = n_ / len;
      for (int i = 0; i < n_; i += len) {
        for (int j = 0; j < len / 2; ++j) {
          const std::complex<double> t = twiddle_[j * step] * work_[i + j + len / 2];
          work_[i + j + len / 2] = work_[i + j] - t;
          work_[i + j] += t;
        }
      }
    }
    for (int k = 0; k <= half; ++k) out[k] = static_cast<float>(std::norm(work_[k]));
    return;
  }
  // Direct DFT for other sizes (e.g. the 400-point frames of log-mel features).
  for (int k = 0; k <= half; ++k) {
    std::complex<double> acc = 0.0;
    int idx = 0;
    for (int i = 0; i < n_; ++i) {
      acc += static_cast<double>(frame[i]) * twiddle_[idx];
      idx += k;
      if (idx >= n_) idx -= n_;
    }
    out[k] = static_cast<float>(std::norm(acc));
  }
}

}  // namespace vla::audio::dsp
