// Image: an 8-bit picture in HWC layout (row-major, channels interleaved, top row first).
//
// The one pixel container every module shares: the renderer fills it, datasets store it as PNG,
// the server streams it as JPEG, and image_torch.h turns it into a float tensor for models.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vla {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;                  // 1 (gray), 3 (RGB) or 4 (RGBA)
  std::vector<std::uint8_t> pixels;  // size height * width * channels

  Image() = default;
  Image(int width, int height, int channels);  // zero-filled

  bool empty() const { return pixels.empty(); }
  std::uint8_t* row(int y) {
    return pixels.data() + static_cast<std::size_t>(y) * width * channels;
  }
  const std::uint8_t* row(int y) const {
    return pixels.data() + static_cast<std::size_t>(y) * width * channels;
  }
  std::uint8_t& at(int x, int y, int c) { return row(y)[x * channels + c]; }
  std::uint8_t at(int x, int y, int c) const { return row(y)[x * channels + c]; }

  friend bool operator==(const Image&, const Image&) = default;
};

// PNG (lossless): read any PNG as 8-bit gray/RGB/RGBA; write atomically.
Image read_png(const std::filesystem::path& path);
Image decode_png(const std::string& bytes, const std::string& source_name = "<memory>");
std::string encode_png(const Image& image);
void write_png(const std::filesystem::path& path, const Image& image);

// JPEG for streaming: quality 1..100. Gray or RGB input (alpha is dropped).
std::string encode_jpeg(const Image& image, int quality = 85);
Image decode_jpeg(const std::string& bytes, const std::string& source_name = "<memory>");

// Bilinear resize (area-averaging when shrinking by more than 2x would alias less; see .cpp).
Image resize(const Image& image, int width, int height);

// Three channels: gray is replicated, alpha dropped; RGB comes back unchanged. Policies take
// RGB, while PNGs from users and tools are often gray or RGBA.
Image to_rgb(Image image);

// Flips rows in place: OpenGL read-backs come bottom-up.
void flip_vertical(Image& image);

}  // namespace vla
