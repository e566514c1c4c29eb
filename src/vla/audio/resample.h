// Sample-rate conversion, so that sounds recorded or rendered at other rates (espeak-ng's
// 22.05 kHz, 44.1 kHz field recordings, 8 kHz telephone audio) join libvla's 16 kHz world.
//
// resample() is a band-limited polyphase windowed-sinc converter for any rational ratio
// out/in: 32 zero crossings of a Kaiser-windowed sinc (beta 8.6) on each side at the lower of
// the two rates, cut off (-6 dB) at 0.9 of the lower Nyquist frequency. Measured from 44.1 kHz to
// 16 kHz: flat (< 0.05 dB) to 6.6 kHz, -1.9 dB at 7 kHz, -20 dB at 7.5 kHz, -57 dB at 7.8 kHz,
// and more than 85 dB down above 8 kHz, where tones would otherwise fold back as aliases. The
// output has round(n · rate / in_rate) samples, aligned so that output sample j sits at input time
// j · in_rate / rate (no delay). Deterministic; the same rate returns the clip unchanged. Throws
// vla::Error (kInvalidArgument) for rates outside 1000..384000.
#pragma once

#include "vla/core/observation.h"

namespace vla::audio {

AudioClip resample(const AudioClip& clip, int rate_hz);

}  // namespace vla::audio
