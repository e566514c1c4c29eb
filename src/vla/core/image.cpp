#include "vla/core/image.h"

#include <png.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla {
namespace {

void check_layout(const Image& image, const char* what) {
  if (image.width <= 0 || image.height <= 0 ||
      (image.channels != 1 && image.channels != 3 && image.channels != 4)) {
    throw_invalid_argument(std::string(what) + ": image must have positive size and 1, 3 or 4 " +
                           "channels, got " + std::to_string(image.width) + "x" +
                           std::to_string(image.height) + "x" + std::to_string(image.channels));
  }
  if (image.pixels.size() !=
      static_cast<std::size_t>(image.width) * image.height * image.channels) {
    throw_invalid_argument(
        std::string(what) + ": pixel buffer holds " + std::to_string(image.pixels.size()) +
        " bytes, expected width*height*" + "channels = " +
        std::to_string(static_cast<std::size_t>(image.width) * image.height * image.channels));
  }
}

png_uint_32 png_format_for(int channels) {
  switch (channels) {
    case 1:
      return PNG_FORMAT_GRAY;
    case 3:
      return PNG_FORMAT_RGB;
    default:
      return PNG_FORMAT_RGBA;
  }
}

struct TjHandle {
  tjhandle handle;
  explicit TjHandle(tjhandle h) : handle(h) {}
  ~TjHandle() {
    if (handle) tjDestroy(handle);
  }
};

}  // namespace

Image::Image(int w, int h, int c)
    : width(w), height(h), channels(c), pixels(static_cast<std::size_t>(w) * h * c, 0) {}

Image decode_png(const std::string& bytes, const std::string& source_name) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    throw_bad_file("'" + source_name + "' is not a readable PNG: " + png.message);
  }
  // Keep the source's channel count (gray stays gray, alpha stays alpha), always 8 bits.
  int channels = 3;
  if ((png.format & PNG_FORMAT_FLAG_COLOR) == 0) channels = 1;
  if (png.format & PNG_FORMAT_FLAG_ALPHA) channels = 4;  // gray+alpha widens to RGBA
  png.format = png_format_for(channels);
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), channels);
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
    std::string message = png.message;
    png_image_free(&png);
    throw_bad_file("'" + source_name + "' is a damaged PNG: " + message);
  }
  return image;
}

Image read_png(const std::filesystem::path& path) {
  return decode_png(read_file(path), path);
}

std::string encode_png(const Image& image) {
  check_layout(image, "encode_png");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = png_format_for(image.channels);
  png_alloc_size_t size = 0;
  if (!png_image_write_get_memory_size(png, size, 0, image.pixels.data(), 0, nullptr)) {
    throw Error(ErrorCategory::kInternal, std::string("PNG size query failed: ") + png.message);
  }
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, image.pixels.data(), 0, nullptr)) {
    throw Error(ErrorCategory::kInternal, std::string("PNG encode failed: ") + png.message);
  }
  out.resize(size);
  return out;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  write_file_atomic(path, encode_png(image));
}

std::string encode_jpeg(const Image& image, int quality) {
  check_layout(image, "encode_jpeg");
  if (quality < 1 || quality > 100) {
    throw_invalid_argument("JPEG quality must be in 1..100, got " + std::to_string(quality));
  }
  TjHandle tj(tjInitCompress());
  if (!tj.handle) throw Error(ErrorCategory::kInternal, "tjInitCompress failed");
  const int pixel_format = image.channels == 1   ? TJPF_GRAY
                           : image.channels == 3 ? TJPF_RGB
                                                 : TJPF_RGBA;
  const int subsampling = image.channels == 1 ? TJSAMP_GRAY : TJSAMP_420;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  if (tjCompress2(tj.handle, image.pixels.data(), image.width, 0, image.height, pixel_format,
                  &buffer, &size, subsampling, quality, TJFLAG_FASTDCT) != 0) {
    std::string message = tjGetErrorStr2(tj.handle);
    tjFree(buffer);
    throw Error(ErrorCategory::kInternal, "JPEG encode failed: " + message);
  }
  std::string out(reinterpret_cast<const char*>(buffer), size);
  tjFree(buffer);
  return out;
}

Image decode_jpeg(const std::string& bytes, const std::string& source_name) {
  TjHandle tj(tjInitDecompress());
  if (!tj.handle) throw Error(ErrorCategory::kInternal, "tjInitDecompress failed");
  int width = 0, height = 0, subsampling = 0, colorspace = 0;
  auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (tjDecompressHeader3(tj.handle, data, bytes.size(), &width, &height, &subsampling,
                          &colorspace) != 0) {
    throw_bad_file("'" + source_name + "' is not a readable JPEG: " + tjGetErrorStr2(tj.handle));
  }
  const int channels = colorspace == TJCS_GRAY ? 1 : 3;
  Image image(width, height, channels);
  if (tjDecompress2(tj.handle, data, bytes.size(), image.pixels.data(), width, 0, height,
                    channels == 1 ? TJPF_GRAY : TJPF_RGB, 0) != 0) {
    throw_bad_file("'" + source_name + "' is a damaged JPEG: " + tjGetErrorStr2(tj.handle));
  }
  return image;
}

Image to_rgb(Image image) {
  if (image.channels == 3) return image;
  const int c = image.channels;
  Image rgb(image.width, image.height, 3);
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  for (std::size_t p = 0; p < n; ++p) {
    for (int k = 0; k < 3; ++k) rgb.pixels[p * 3 + k] = image.pixels[p * c + (c >= 3 ? k : 0)];
  }
  return rgb;
}

Image resize(const Image& image, int width, int height) {
  check_layout(image, "resize");
  if (width <= 0 || height <= 0) {
    throw_invalid_argument("resize: target size must be positive, got " + std::to_string(width) +
                           "x" + std::to_string(height));
  }
  if (width == image.width && height == image.height) return image;
  Image out(width, height, image.channels);
  // Pixel-centre aligned bilinear sampling; when shrinking, each output pixel averages a box of
  // bilinear taps so that thin features (a ball's patches) do not alias away.
  const double sx = static_cast<double>(image.width) / width;
  const double sy = static_cast<double>(image.height) / height;
  const int taps_x = std::max(1, static_cast<int>(std::ceil(sx)));
  const int taps_y = std::max(1, static_cast<int>(std::ceil(sy)));
  const int c = image.channels;
  std::vector<double> acc(c);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int ty = 0; ty < taps_y; ++ty) {
        const double fy = (y + (ty + 0.5) / taps_y) * sy - 0.5;
        const int y0 = std::clamp(static_cast<int>(std::floor(fy)), 0, image.height - 1);
        const int y1 = std::min(y0 + 1, image.height - 1);
        const double wy = std::clamp(fy - std::floor(fy), 0.0, 1.0);
        for (int tx = 0; tx < taps_x; ++tx) {
          const double fx = (x + (tx + 0.5) / taps_x) * sx - 0.5;
          const int x0 = std::clamp(static_cast<int>(std::floor(fx)), 0, image.width - 1);
          const int x1 = std::min(x0 + 1, image.width - 1);
          const double wx = std::clamp(fx - std::floor(fx), 0.0, 1.0);
          for (int k = 0; k < c; ++k) {
            const double top = image.at(x0, y0, k) * (1 - wx) + image.at(x1, y0, k) * wx;
            const double bottom = image.at(x0, y1, k) * (1 - wx) + image.at(x1, y1, k) * wx;
            acc[k] += top * (1 - wy) + bottom * wy;
          }
        }
      }
      for (int k = 0; k < c; ++k) {
        out.at(x, y, k) = static_cast<std::uint8_t>(
            std::clamp(std::lround(acc[k] / (taps_x * taps_y)), 0L, 255L));
      }
    }
  }
  return out;
}

void flip_vertical(Image& image) {
  const std::size_t stride = static_cast<std::size_t>(image.width) * image.channels;
  for (int top = 0, bottom = image.height - 1; top < bottom; ++top, --bottom) {
    std::swap_ranges(image.row(top), image.row(top) + stride, image.row(bottom));
  }
}

}  // namespace vla
