#include "vla/core/image.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include "vla/core/error.h"

namespace {

vla::Image gradient(int w, int h, int c) {
  vla::Image image(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k)
        image.at(x, y, k) = static_cast<std::uint8_t>((x * 7 + y * 3 + k * 50) % 256);
  return image;
}

TEST(Image, PngRoundTripIsLosslessForEveryChannelCount) {
  for (int c : {1, 3, 4}) {
    const auto image = gradient(37, 21, c);
    const auto decoded = vla::decode_png(vla::encode_png(image));
    EXPECT_EQ(decoded, image) << "channels " << c;
  }
}

TEST(Image, PngFileRoundTrip) {
  const auto path = std::filesystem::path(VLA_TEST_TMP_DIR) / "round.png";
  const auto image = gradient(16, 9, 3);
  vla::write_png(path, image);
  EXPECT_EQ(vla::read_png(path), image);
}

TEST(Image, BadPngIsABadFileError) {
  try {
    vla::decode_png("not a png at all", "fake.png");
    FAIL() << "expected an error";
  } catch (const vla::Error& e) {
    EXPECT_EQ(e.category(), vla::ErrorCategory::kBadFile);
    EXPECT_NE(std::string(e.what()).find("fake.png"), std::string::npos);
  }
  auto bytes = vla::encode_png(gradient(32, 32, 3));
  bytes.resize(bytes.size() / 2);  // truncated
  EXPECT_THROW(vla::decode_png(bytes, "half.png"), vla::Error);
}

TEST(Image, JpegDecodesWithTheSystemLibraryToTheRightSize) {
  const auto image = gradient(64, 48, 3);
  const std::string jpeg = vla::encode_jpeg(image, 90);
  ASSERT_GT(jpeg.size(), 100u);
  // Decode with libturbojpeg directly, not through our own decoder.
  tjhandle tj = tjInitDecompress();
  int w = 0, h = 0, sub = 0, cs = 0;
  ASSERT_EQ(tjDecompressHeader3(tj, reinterpret_cast<const unsigned char*>(jpeg.data()),
                                jpeg.size(), &w, &h, &sub, &cs),
            0);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3);
  ASSERT_EQ(tjDecompress2(tj, reinterpret_cast<const unsigned char*>(jpeg.data()), jpeg.size(),
                          rgb.data(), w, 0, h, TJPF_RGB, 0),
            0);
  tjDestroy(tj);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  // Lossy, but close: mean absolute error of a smooth gradient stays small.
  double error = 0;
  for (std::size_t i = 0; i < rgb.size(); ++i)
    error += std::abs(int(rgb[i]) - int(image.pixels[i]));
  EXPECT_LT(error / rgb.size(), 12.0);
  EXPECT_THROW(vla::encode_jpeg(image, 0), vla::Error);
}

TEST(Image, ResizeKeepsFlatColourAndSize) {
  vla::Image flat(40, 30, 3);
  for (std::size_t i = 0; i < flat.pixels.size(); i += 3) {
    flat.pixels[i] = 200;
    flat.pixels[i + 1] = 10;
    flat.pixels[i + 2] = 99;
  }
  for (auto [w, h] : {std::pair{20, 15}, {80, 60}, {7, 3}}) {
    const auto out = vla::resize(flat, w, h);
    ASSERT_EQ(out.width, w);
    ASSERT_EQ(out.height, h);
    EXPECT_EQ(out.at(w / 2, h / 2, 0), 200);
    EXPECT_EQ(out.at(w - 1, h - 1, 2), 99);
  }
  EXPECT_THROW(vla::resize(flat, 0, 3), vla::Error);
}

TEST(Image, ResizeDownAveragesACheckerboardToGray) {
  vla::Image checker(64, 64, 1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) checker.at(x, y, 0) = ((x + y) % 2) ? 255 : 0;
  const auto small = vla::resize(checker, 8, 8);
  for (auto p : small.pixels) EXPECT_NEAR(p, 128, 20);
}

TEST(Image, FlipVerticalSwapsRows) {
  auto image = gradient(5, 4, 3);
  const auto original = image;
  vla::flip_vertical(image);
  EXPECT_EQ(image.at(2, 0, 1), original.at(2, 3, 1));
  vla::flip_vertical(image);
  EXPECT_EQ(image, original);
}

TEST(Image, EncodeRejectsInconsistentBuffers) {
  vla::Image broken(4, 4, 3);
  broken.pixels.resize(5);
  EXPECT_THROW(vla::encode_png(broken), vla::Error);
}

}  // namespace

namespace vla {
namespace {

TEST(ImageToRgb, ReplicatesGrayAndDropsAlpha) {
  Image gray(2, 1, 1);
  gray.pixels = {10, 200};
  EXPECT_EQ(to_rgb(gray).pixels, (std::vector<std::uint8_t>{10, 10, 10, 200, 200, 200}));
  Image rgba(2, 1, 4);
  rgba.pixels = {1, 2, 3, 4, 5, 6, 7, 8};
  const Image rgb = to_rgb(rgba);
  EXPECT_EQ(rgb.channels, 3);
  EXPECT_EQ(rgb.pixels, (std::vector<std::uint8_t>{1, 2, 3, 5, 6, 7}));
  EXPECT_EQ(to_rgb(rgb).pixels, rgb.pixels);
}

}  // namespace
}  // namespace vla
