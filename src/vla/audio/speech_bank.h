// A bank of real speech for the corpus's speech class: short English utterances rendered by
// espeak-ng (Debian package `espeak-ng`, installed by scripts/setup), the one sound in the
// corpus that is not synthesised by libvla itself.
//
// build_speech_bank(dir, count, seed) renders `count` utterances: 2-7 words drawn from a
// built-in word list (or a short command sentence), each with a voice (en, en-us, en-gb, ... and
// male/female variants such as en+m3, en+f2), a pitch (espeak -p 20..80) and a speed (-s
// 120..210 words per minute) drawn from (seed, index). espeak-ng runs as a child process with
// its arguments passed directly (posix_spawnp, no shell), writes 22.05 kHz WAV, which is
// resampled to 16 kHz (resample.h), trimmed of leading/trailing silence and peak-normalised to
// 1.0. The directory then holds NNNNNN.wav files and `manifest.tsv` (written last, atomically:
// a bank without it is incomplete). The same seed gives the same texts, voices and settings;
// the samples are espeak-ng's (the same for one espeak-ng version).
//
// Throws vla::Error: kUnsupported "espeak-ng not found ... install espeak-ng (scripts/setup)"
// when the program is missing; kIo when it fails; kBadFile from load_speech_bank for a missing
// or malformed manifest or a clip it names that is missing, unreadable or empty;
// kInvalidArgument for count < 1. One build per directory at a time (espeak-ng writes a scratch
// file there).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vla/core/observation.h"

namespace vla::audio {

struct SpeechClip {
  std::string file;   // relative to the bank directory
  std::string text;   // what was said
  std::string voice;  // espeak-ng -v
  int pitch = 50;     // espeak-ng -p
  int speed = 175;    // espeak-ng -s (words per minute)
  AudioClip audio;    // 16 kHz mono, peak 1.0
};

struct SpeechBank {
  std::vector<SpeechClip> clips;
};

// True when `espeak-ng` can be run (found on PATH).
bool espeak_available();

// Renders the bank into `dir` (created; existing clips in it are overwritten) and returns it.
SpeechBank build_speech_bank(const std::string& dir, int count, std::uint64_t seed);
// `dir` is the bank, or a directory holding one as speech_bank/ (what `vla sounds --out DIR
// --speech N` writes).
SpeechBank load_speech_bank(const std::string& dir);

// What a microphone plays for a speech event (microphone.h): one utterance of the bank, picked
// by the event's seed alone (the same seed, the same clip), at sample_rate_hz. Throws vla::Error
// (invalid argument) for an empty bank.
std::vector<float> speech_waveform(const SpeechBank& bank, std::uint64_t seed, int sample_rate_hz);

}  // namespace vla::audio
