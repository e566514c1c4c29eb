// One synthesizer per sound kind (internal to vla_audio; synthesize() in synth.h dispatches).
// Each takes an Rng seeded from the event seed and returns raw samples; synthesize() normalises.
#pragma once

#include <array>
#include <vector>

#include "vla/core/rng.h"

namespace vla::audio::detail {

// MIDI notes the piano distractor plays: chosen (by a search over equal-tempered notes, 12
// harmonics below kPianoMaxHarmonicHz, inharmonicity kPianoInharmonicity) so that even all of
// them together come within kPianoBellMarginHz of at most one partial of each bell pitch.
inline constexpr std::array<int, 9> kPianoNotes = {51, 55, 67, 78, 79, 81, 82, 83, 85};
inline constexpr int kPianoMaxHarmonics = 12;
inline constexpr double kPianoMaxHarmonicHz = 4500.0;
inline constexpr double kPianoInharmonicity = 0.0002;
inline constexpr double kPianoBellMarginHz = 70.0;

// Frequency of harmonic k (1-based) of a piano string with fundamental f0.
double piano_harmonic_hz(double f0, int k);
double midi_to_hz(int note);

std::vector<float> synth_bell(Rng& rng, int rate);
std::vector<float> synth_piano(Rng& rng, int rate);
std::vector<float> synth_bark(Rng& rng, int rate);
std::vector<float> synth_clap(Rng& rng, int rate);
std::vector<float> synth_babble(Rng& rng, int rate);

}  // namespace vla::audio::detail
