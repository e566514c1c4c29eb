#include "vla/serve/image_upload.h"

#include <cstdint>
#include <optional>
#include <utility>

#include "vla/core/error.h"

namespace vla::serve {

namespace {

constexpr std::string_view kPngMagic = "\x89PNG\r\n\x1a\n";

std::uint32_t be32(const std::string& b, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3]));
}
int be16(const std::string& b, std::size_t at) {
  return (static_cast<unsigned char>(b[at]) << 8) | static_cast<unsigned char>(b[at + 1]);
}

// (width, height) from the IHDR chunk, which the PNG format requires to come first.
std::optional<std::pair<long, long>> png_size(const std::string& b) {
  if (b.size() < 24 || b.compare(12, 4, "IHDR") != 0) return std::nullopt;
  return std::pair<long, long>(be32(b, 16), be32(b, 20));
}

// (width, height) from the first start-of-frame marker, walking the marker segments.
std::optional<std::pair<long, long>> jpeg_size(const std::string& b) {
  std::size_t at = 2;
  while (at + 9 < b.size()) {
    if (static_cast<unsigned char>(b[at]) != 0xFF) return std::nullopt;
    const int marker = static_cast<unsigned char>(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) return std::pair<long, long>(be16(b, at + 7), be16(b, at + 5));
    at += 2 + static_cast<std::size_t>(be16(b, at + 2));
  }
  return std::nullopt;
}

}  // namespace

Image decode_uploaded_image(const std::string& bytes, std::string_view what,
                            const ImageLimits& limits) {
  const std::string name(what);
  const bool png = bytes.size() >= kPngMagic.size() && bytes.compare(0, 8, kPngMagic) == 0;
  const bool jpeg = bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
                    static_cast<unsigned char>(bytes[1]) == 0xD8 &&
                    static_cast<unsigned char>(bytes[2]) == 0xFF;
  if (!png && !jpeg) throw_invalid_argument(name + ": not a PNG or JPEG image");
  const auto size = png ? png_size(bytes) : jpeg_size(bytes);
  if (!size) throw_invalid_argument(name + ": corrupt " + (png ? "PNG" : "JPEG") + " header");
  if (size->first <= 0 || size->second <= 0 || size->first > limits.max_width ||
      size->second > limits.max_height) {
    throw_invalid_argument(name + ": image is " + std::to_string(size->first) + "x" +
                           std::to_string(size->second) + ", the limit is " +
                           std::to_string(limits.max_width) + "x" +
                           std::to_string(limits.max_height));
  }
  // Corrupt pixel data throws a bad-file vla::Error naming `what`: a 400 for the client.
  return to_rgb(png ? decode_png(bytes, name) : decode_jpeg(bytes, name));
}

}  // namespace vla::serve
