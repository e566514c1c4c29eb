#include "vla/sim/gif_writer.h"

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::sim {
namespace {

constexpr int kLevelsR = 6, kLevelsG = 7, kLevelsB = 6;

void put16(std::string& out, int v) {
  out += static_cast<char>(v & 0xFF);
  out += static_cast<char>((v >> 8) & 0xFF);
}

std::uint8_t palette_index(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const int ri = (r * (kLevelsR - 1) + 127) / 255;
  const int gi = (g * (kLevelsG - 1) + 127) / 255;
  const int bi = (b * (kLevelsB - 1) + 127) / 255;
  return static_cast<std::uint8_t>((ri * kLevelsG + gi) * kLevelsB + bi);
}

// Packs variable-width codes LSB-first into 255-byte sub-blocks.
class BitPacker {
 public:
  explicit BitPacker(std::string& out) : out_(out) {}
  void put(int code, int bits) {
    buffer_ |= static_cast<std::uint32_t>(code) << count_;
    count_ += bits;
    while (count_ >= 8) {
      byte(static_cast<std::uint8_t>(buffer_ & 0xFF));
      buffer_ >>= 8;
      count_ -= 8;
    }
  }
  void flush() {
    if (count_ > 0) byte(static_cast<std::uint8_t>(buffer_ & 0xFF));
    buffer_ = 0;
    count_ = 0;
    if (!block_.empty()) emit_block();
    out_ += '\0';  // block terminator
  }

 private:
  void byte(std::uint8_t b) {
    block_.push_back(b);
    if (block_.size() == 255) emit_block();
  }
  void emit_block() {
    out_ += static_cast<char>(block_.size());
    out_.append(reinterpret_cast<const char*>(block_.data()), block_.size());
    block_.clear();
  }
  std::string& out_;
  std::vector<std::uint8_t> block_;
  std::uint32_t buffer_ = 0;
  int count_ = 0;
};

void lzw_encode(const std::vector<std::uint8_t>& indices, std::string& out) {
  constexpr int kMinCodeSize = 8, kClear = 256, kEnd = 257, kMaxCode = 4095;
  out += static_cast<char>(kMinCodeSize);
  BitPacker packer(out);
  std::unordered_map<std::uint32_t, int> table;
  int next_code = kEnd + 1, code_size = kMinCodeSize + 1;
  packer.put(kClear, code_size);
  int prefix = -1;
  for (std::uint8_t symbol : indices) {
    if (prefix < 0) {
      prefix = symbol;
      continue;
    }
    const std::uint32_t key = (static_cast<std::uint32_t>(prefix) << 8) | symbol;
    const auto it = table.find(key);
    if (it != table.end()) {
      prefix = it->second;
      continue;
    }
    packer.put(prefix, code_size);
    if (next_code <= kMaxCode) {
      table.emplace(key, next_code);
      if (next_code == (1 << code_size) && code_size < 12) ++code_size;
      ++next_code;
    } else {
      // Table full: start over, as decoders expect after a clear code.
      packer.put(kClear, code_size);
      table.clear();
      next_code = kEnd + 1;
      code_size = kMinCodeSize + 1;
    }
    prefix = symbol;
  }
  if (prefix >= 0) packer.put(prefix, code_size);
  packer.put(kEnd, code_size);
  packer.flush();
}

}  // namespace

GifWriter::GifWriter(int width, int height, int delay_cs)
    : width_(width), height_(height), delay_cs_(delay_cs) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    throw_invalid_argument("GIF size must be in [1, 65535]");
  }
  bytes_ = "GIF89a";
  put16(bytes_, width);
  put16(bytes_, height);
  bytes_ += static_cast<char>(0xF7);  // global colour table of 256 entries
  bytes_ += '\0';
  bytes_ += '\0';
  for (int i = 0; i < 256; ++i) {
    const int ri = i / (kLevelsG * kLevelsB), gi = (i / kLevelsB) % kLevelsG, bi = i % kLevelsB;
    const bool used = i < kLevelsR * kLevelsG * kLevelsB;
    bytes_ += static_cast<char>(used ? ri * 255 / (kLevelsR - 1) : 0);
    bytes_ += static_cast<char>(used ? gi * 255 / (kLevelsG - 1) : 0);
    bytes_ += static_cast<char>(used ? bi * 255 / (kLevelsB - 1) : 0);
  }
  // Loop forever (NETSCAPE2.0 application extension).
  bytes_ += "\x21\xFF\x0BNETSCAPE2.0\x03\x01";
  put16(bytes_, 0);
  bytes_ += '\0';
}

void GifWriter::add_frame(const Image& rgb) {
  if (rgb.width != width_ || rgb.height != height_ || rgb.channels != 3) {
    throw_invalid_argument("GIF frame must be " + std::to_string(width_) + "x" +
                           std::to_string(height_) + " RGB");
  }
  bytes_ += "\x21\xF9\x04";
  bytes_ += '\0';
  put16(bytes_, delay_cs_);
  bytes_ += '\0';
  bytes_ += '\0';
  bytes_ += '\x2C';
  put16(bytes_, 0);
  put16(bytes_, 0);
  put16(bytes_, width_);
  put16(bytes_, height_);
  bytes_ += '\0';
  std::vector<std::uint8_t> indices(static_cast<std::size_t>(width_) * height_);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    indices[i] = palette_index(rgb.pixels[3 * i], rgb.pixels[3 * i + 1], rgb.pixels[3 * i + 2]);
  }
  lzw_encode(indices, bytes_);
  ++frames_;
}

std::string GifWriter::finish() {
  return bytes_ + "\x3B";
}

void GifWriter::write(const std::filesystem::path& path) {
  write_file_atomic(path, finish());
}

}  // namespace vla::sim
