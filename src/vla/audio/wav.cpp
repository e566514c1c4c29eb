#include "vla/audio/wav.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "vla/audio/resample.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::audio {
namespace {

constexpr std::uint16_t kFormatPcm = 1;
constexpr std::uint16_t kFormatFloat = 3;
constexpr std::uint16_t kFormatExtensible = 0xFFFE;

void put_u16(std::string& s, std::uint16_t v) {
  s.push_back(static_cast<char>(v & 0xFF));
  s.push_back(static_cast<char>(v >> 8));
}
void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::uint16_t get_u16(const std::string& s, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(s[at]) |
                                    (static_cast<unsigned char>(s[at + 1]) << 8));
}
std::uint32_t get_u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string encode_wav(const AudioClip& clip) {
  if (clip.sample_rate_hz <= 0) {
    throw_invalid_argument("audio::write_wav: sample_rate_hz must be > 0, got " +
                           std::to_string(clip.sample_rate_hz));
  }
  const std::uint64_t data_bytes = 2ull * clip.samples.size();
  if (data_bytes > 0xFFFFFFFFull - 36) {
    throw_invalid_argument("audio::write_wav: clip too long for a WAV file (" +
                           std::to_string(clip.samples.size()) + " samples)");
  }
  std::string s;
  s.reserve(44 + data_bytes);
  s += "RIFF";
  put_u32(s, static_cast<std::uint32_t>(36 + data_bytes));
  s += "WAVEfmt ";
  put_u32(s, 16);
  put_u16(s, kFormatPcm);
  put_u16(s, 1);  // mono
  put_u32(s, static_cast<std::uint32_t>(clip.sample_rate_hz));
  put_u32(s, static_cast<std::uint32_t>(clip.sample_rate_hz) * 2);  // bytes per second
  put_u16(s, 2);                                                    // block align
  put_u16(s, 16);                                                   // bits per sample
  s += "data";
  put_u32(s, static_cast<std::uint32_t>(data_bytes));
  for (float v : clip.samples) {
    // NaN becomes silence; everything else is clipped, then scaled by 32767 (symmetric, so that
    // reading divides by the same number and a second write gives the same integers).
    const float c = std::isnan(v) ? 0.0f : std::clamp(v, -1.0f, 1.0f);
    const auto q = static_cast<std::int16_t>(std::lround(c * 32767.0f));
    put_u16(s, static_cast<std::uint16_t>(q));
  }
  return s;
}

AudioClip decode_wav(const std::string& bytes, const std::string& source_name) {
  const std::string where = "WAV '" + source_name + "': ";
  if (bytes.size() < 12 || bytes.compare(0, 4, "RIFF") != 0 || bytes.compare(8, 4, "WAVE") != 0) {
    throw_bad_file(where + "not a RIFF/WAVE file (expected 'RIFF....WAVE' in the first 12 bytes)");
  }
  std::uint16_t format = 0, channels = 0, bits = 0, block_align = 0;
  std::uint32_t rate = 0;
  bool have_fmt = false;
  std::size_t data_at = 0, data_size = 0;
  bool have_data = false;
  std::size_t at = 12;
  while (at + 8 <= bytes.size()) {
    const std::string id = bytes.substr(at, 4);
    const std::uint32_t size = get_u32(bytes, at + 4);
    const std::size_t body = at + 8;
    if (size > bytes.size() - body) {
      throw_bad_file(where + "truncated: chunk '" + id + "' declares " + std::to_string(size) +
                     " bytes but only " + std::to_string(bytes.size() - body) + " remain");
    }
    if (id == "fmt ") {
      if (size < 16) {
        throw_bad_file(where + "fmt chunk is " + std::to_string(size) + " bytes, expected >= 16");
      }
      format = get_u16(bytes, body);
      channels = get_u16(bytes, body + 2);
      rate = get_u32(bytes, body + 4);
      block_align = get_u16(bytes, body + 12);
      bits = get_u16(bytes, body + 14);
      if (format == kFormatExtensible) {
        if (size < 40) {
          throw_bad_file(where + "WAVE_FORMAT_EXTENSIBLE fmt chunk is " + std::to_string(size) +
                         " bytes, expected 40");
        }
        format = get_u16(bytes, body + 24);  // first two bytes of the sub-format GUID
      }
      have_fmt = true;
    } else if (id == "data") {
      data_at = body;
      data_size = size;
      have_data = true;
      break;
    }
    at = body + size + (size & 1);  // chunks are padded to even sizes
  }
  if (!have_fmt) throw_bad_file(where + "no 'fmt ' chunk before the audio data");
  if (!have_data) throw_bad_file(where + "no 'data' chunk");
  if (channels == 0) throw_bad_file(where + "fmt chunk says 0 channels");
  if (rate == 0 || rate > 1000000) {
    throw_bad_file(where + "sample rate " + std::to_string(rate) + " Hz is not in 1..1000000");
  }
  const bool pcm16 = format == kFormatPcm && bits == 16;
  const bool float32 = format == kFormatFloat && bits == 32;
  if (!pcm16 && !float32) {
    throw Error(ErrorCategory::kUnsupported,
                where + "format " + std::to_string(format) + " with " + std::to_string(bits) +
                    " bits per sample; supported: 16-bit PCM (1) and 32-bit float (3)");
  }
  const std::size_t sample_bytes = bits / 8;
  if (block_align != sample_bytes * channels) {
    throw_bad_file(where + "block align " + std::to_string(block_align) + " does not match " +
                   std::to_string(channels) + " channels of " + std::to_string(bits) + " bits");
  }
  if (data_size % block_align != 0) {
    throw_bad_file(where + "data chunk of " + std::to_string(data_size) +
                   " bytes is not a whole number of " + std::to_string(block_align) +
                   "-byte frames");
  }
  AudioClip clip;
  clip.sample_rate_hz = static_cast<int>(rate);
  const std::size_t frames = data_size / block_align;
  clip.samples.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    double sum = 0.0;
    for (std::size_t c = 0; c < channels; ++c) {
      const std::size_t p = data_at + f * block_align + c * sample_bytes;
      if (pcm16) {
        sum += static_cast<std::int16_t>(get_u16(bytes, p)) / 32767.0;
      } else {
        const std::uint32_t u = get_u32(bytes, p);
        float v;
        std::memcpy(&v, &u, sizeof v);
        sum += std::isfinite(v) ? v : 0.0;
      }
    }
    clip.samples[f] = static_cast<float>(std::clamp(sum / channels, -1.0, 1.0));
  }
  return clip;
}

void write_wav(const std::string& path, const AudioClip& clip) {
  write_file_atomic(path, encode_wav(clip));
}

AudioClip read_wav(const std::string& path) {
  return decode_wav(read_file(path), path);
}

AudioClip read_wav(const std::string& path, int target_rate_hz) {
  return resample(read_wav(path), target_rate_hz);
}

}  // namespace vla::audio
