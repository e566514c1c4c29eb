// The bell's spectral signature, shared by the synthesizer (which rings these partials) and the
// detector (which listens for them). Bells ring at one of kBellPitchesHz; each pitch sounds the
// partials pitch * kBellPartialRatios (the inharmonic modes of a free bar / hand bell). The piano
// distractor's notes are chosen so that their harmonics miss these partials (see synth_piano.cpp).
#pragma once

#include <array>

namespace vla::audio {

inline constexpr std::array<double, 5> kBellPitchesHz = {600.0, 750.0, 900.0, 1050.0, 1250.0};
inline constexpr std::array<double, 3> kBellPartialRatios = {1.0, 2.756, 5.404};

}  // namespace vla::audio
