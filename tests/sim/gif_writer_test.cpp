#include "vla/sim/gif_writer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "vla/core/error.h"
#include "vla/core/rng.h"

namespace vla::sim {
namespace {

// A reference GIF LZW decoder (the textbook algorithm), independent of the encoder's tables.
std::vector<std::uint8_t> lzw_decode(const std::string& bytes, std::size_t& pos, int min_code) {
  std::string data;
  while (true) {
    const auto n = static_cast<std::uint8_t>(bytes.at(pos++));
    if (n == 0) break;
    data += bytes.substr(pos, n);
    pos += n;
  }
  const int clear = 1 << min_code, end = clear + 1;
  std::vector<std::vector<std::uint8_t>> table;
  auto reset = [&] {
    table.assign(clear + 2, {});
    for (int i = 0; i < clear; ++i) table[i] = {static_cast<std::uint8_t>(i)};
  };
  reset();
  int size = min_code + 1;
  std::size_t bit = 0;
  std::vector<std::uint8_t> out, previous;
  while (bit + size <= data.size() * 8) {
    int code = 0;
    for (int k = 0; k < size; ++k, ++bit) {
      code |= ((static_cast<std::uint8_t>(data[bit / 8]) >> (bit % 8)) & 1) << k;
    }
    if (code == clear) {
      reset();
      size = min_code + 1;
      previous.clear();
      continue;
    }
    if (code == end) break;
    std::vector<std::uint8_t> entry;
    if (code < static_cast<int>(table.size())) {
      entry = table[code];
    } else {
      entry = previous;
      entry.push_back(previous.at(0));
    }
    out.insert(out.end(), entry.begin(), entry.end());
    if (!previous.empty() && table.size() < 4096) {
      auto added = previous;
      added.push_back(entry[0]);
      table.push_back(added);
      if (table.size() == (1u << size) && size < 12) ++size;
    }
    previous = entry;
  }
  return out;
}

TEST(GifWriter, FramesDecodeToThePaletteIndicesOfTheInput) {
  const int w = 83, h = 61;  // odd sizes and enough pixels to fill the 4096-code table
  GifWriter gif(w, h, 10);
  std::vector<Image> frames;
  Rng rng(3);
  for (int f = 0; f < 3; ++f) {
    Image im(w, h, 3);
    for (auto& p : im.pixels) p = static_cast<std::uint8_t>(rng.uniform_int(0, 255));
    frames.push_back(im);
    gif.add_frame(im);
  }
  const std::string bytes = gif.finish();
  ASSERT_EQ(bytes.substr(0, 6), "GIF89a");
  EXPECT_EQ(static_cast<std::uint8_t>(bytes.back()), 0x3B);
  const std::string palette = bytes.substr(13, 768);

  std::size_t pos = 13 + 768 + 19;  // header, palette, NETSCAPE loop extension
  for (int f = 0; f < 3; ++f) {
    ASSERT_EQ(static_cast<std::uint8_t>(bytes[pos]), 0x21);  // graphic control extension
    pos += 8;
    ASSERT_EQ(static_cast<std::uint8_t>(bytes[pos]), 0x2C);  // image descriptor
    pos += 10;
    const int min_code = bytes[pos++];
    const auto indices = lzw_decode(bytes, pos, min_code);
    ASSERT_EQ(indices.size(), static_cast<std::size_t>(w * h));
    // Each decoded colour is within one palette step of the input pixel.
    for (int i = 0; i < w * h; ++i) {
      for (int c = 0; c < 3; ++c) {
        const int decoded = static_cast<std::uint8_t>(palette[3 * indices[i] + c]);
        EXPECT_LE(std::abs(decoded - frames[f].pixels[3 * i + c]), 26)
            << "frame " << f << " px " << i;
      }
    }
  }
}

TEST(GifWriter, RejectsFramesOfTheWrongSize) {
  GifWriter gif(8, 8, 10);
  EXPECT_THROW(gif.add_frame(Image(9, 8, 3)), vla::Error);
  EXPECT_THROW(gif.add_frame(Image(8, 8, 1)), vla::Error);
}

}  // namespace
}  // namespace vla::sim
