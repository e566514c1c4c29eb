// One synthesizer per sound kind (internal to vla_audio; synthesize() in synth.h dispatches).
// Each takes an Rng seeded from the event seed and returns raw samples; synthesize() normalises.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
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

// The corpus classes (corpus.h). Bells: synth_bells.cpp; beeps, sirens, whistles and phones:
// synth_signals.cpp; knocks, steps, glass, keys and motors: synth_household.cpp; water, wind and
// rain: synth_nature.cpp.
std::vector<float> synth_bicycle_bell(Rng& rng, int rate);
std::vector<float> synth_doorbell(Rng& rng, int rate);
std::vector<float> synth_church_bell(Rng& rng, int rate);
std::vector<float> synth_alarm(Rng& rng, int rate);
std::vector<float> synth_siren(Rng& rng, int rate);
std::vector<float> synth_whistle(Rng& rng, int rate);
std::vector<float> synth_phone_ring(Rng& rng, int rate);
std::vector<float> synth_knock(Rng& rng, int rate);
std::vector<float> synth_footsteps(Rng& rng, int rate);
std::vector<float> synth_glass(Rng& rng, int rate);
std::vector<float> synth_typing(Rng& rng, int rate);
std::vector<float> synth_machinery(Rng& rng, int rate);
std::vector<float> synth_water(Rng& rng, int rate);
std::vector<float> synth_wind(Rng& rng, int rate);
std::vector<float> synth_rain(Rng& rng, int rate);

// Shared pieces of the corpus synthesizers (synth_parts.cpp).
// Adds amp·e^(-t/tau)·sin(2πft + phase) from sample `start` to the end of `out` (or until the
// envelope is below -80 dB), with a 1 ms attack so that strikes do not click.
void add_decaying_sine(std::vector<float>& out, std::size_t start, double hz, double amp,
                       double tau_s, double phase, int rate);
// Adds a struck-noise impulse: hash noise with an exponential decay `tau_s` through a resonator
// at centre_hz (bandwidth bw_hz), `len_s` long, from `start`.
void add_noise_hit(std::vector<float>& out, std::size_t start, double centre_hz, double bw_hz,
                   double amp, double tau_s, double len_s, std::uint64_t noise_seed, int rate);
// Samples for `seconds`, never more than 1.5 s (the synthesizers' length contract).
std::size_t clip_samples(double seconds, int rate);

}  // namespace vla::audio::detail
