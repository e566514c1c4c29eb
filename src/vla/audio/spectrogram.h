// Short-time spectra, log-mel features (the input of audio encoders) and a picture of them.
//
// log_mel: Hann-windowed frames of n_fft samples every hop samples, centred (the clip is
// zero-padded by n_fft / 2 on both sides), so a clip of n > 0 samples gives 1 + n / hop frames
// and an empty clip none. Each frame: power spectrum |X|^2 through n_mels triangular filters on
// the HTK mel scale from 0 Hz to rate / 2 (a filter narrower than a bin takes the bin nearest its
// centre), then ln(max(power, 1e-10)). Result [frames][n_mels],
// low frequencies first. Throws vla::Error (kInvalidArgument) when n_mels < 1, n_fft < 16,
// hop < 1, or n_mels > n_fft / 2.
#pragma once

#include <vector>

#include "vla/core/image.h"
#include "vla/core/observation.h"

namespace vla::audio {

// Power spectrum |X_k|^2, k = 0..n/2, of one frame of any length n >= 2 (radix-2 FFT when n is a
// power of two, a direct DFT otherwise). The caller applies any window.
std::vector<float> power_spectrum(const std::vector<float>& frame);

std::vector<std::vector<float>> log_mel(const AudioClip& clip, int n_mels = 64, int n_fft = 400,
                                        int hop = 160);

// An RGB picture of log_mel(clip, n_mels): one column per frame, one row per mel band (low
// frequencies at the bottom), a 70 dB range below the loudest bin mapped through an
// inferno-like colour map. An empty clip gives a 1-column black image.
vla::Image spectrogram_image(const AudioClip& clip, int n_mels = 64);

}  // namespace vla::audio
