// Power spectra of real frames (internal to vla_audio): a plan holds the twiddle factors for one
// frame length so that the many frames of a clip share them.
#pragma once

#include <complex>
#include <vector>

namespace vla::audio::dsp {

class PowerSpectrum {
 public:
  explicit PowerSpectrum(int n);  // n >= 2
  int size() const { return n_; }
  // |X_k|^2 for k = 0..n/2 of frame (size n) into out (resized to n/2 + 1).
  void compute(const float* frame, std::vector<float>& out);

 private:
  int n_;
  bool pow2_;
  std::vector<std::complex<double>> twiddle_;  // exp(-2 pi i k / n), k < n
  std::vector<int> bitrev_;
  std::vector<std::complex<double>> work_;
};

}  // namespace vla::audio::dsp
