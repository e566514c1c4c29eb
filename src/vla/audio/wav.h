// WAV files, so that a person can listen to an episode.
//
// write_wav writes 16-bit PCM mono at clip.sample_rate_hz (samples clipped to [-1, 1], scaled by
// 32767 and rounded), atomically. read_wav reads 16-bit PCM or 32-bit IEEE float, mono or
// multi-channel (channels are averaged to mono), including WAVE_FORMAT_EXTENSIBLE headers; 16-bit
// samples come back as q / 32767 (clipped to [-1, 1]), so write(read(write(x))) reproduces the
// same 16-bit samples. Throws vla::Error: kIo when the file cannot be read, kBadFile naming what
// is wrong (not RIFF/WAVE, missing or short fmt chunk, missing data chunk, a chunk running past
// the end of the file), kUnsupported for other encodings.
#pragma once

#include <string>

#include "vla/core/observation.h"

namespace vla::audio {

void write_wav(const std::string& path, const AudioClip& clip);
AudioClip read_wav(const std::string& path);
// read_wav, then resample() (resample.h) to `target_rate_hz` (unchanged when it already is).
AudioClip read_wav(const std::string& path, int target_rate_hz);

// The same on bytes in memory; `source_name` names the data in error messages.
std::string encode_wav(const AudioClip& clip);
AudioClip decode_wav(const std::string& bytes, const std::string& source_name = "<memory>");

}  // namespace vla::audio
