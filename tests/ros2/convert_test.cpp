// Message conversions: images in every supported encoding, malformed images refused with the
// reason, odometry and time round trips.
#include "vla/ros2/convert.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vla/core/error.h"

namespace vla::ros2 {
namespace {

Image gradient(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      img.at(x, y, 0) = static_cast<std::uint8_t>(x);
      img.at(x, y, 1) = static_cast<std::uint8_t>(y);
      img.at(x, y, 2) = static_cast<std::uint8_t>(x + y);
    }
  }
  return img;
}

TEST(Ros2Convert, Rgb8RoundTrips) {
  const Image img = gradient(7, 5);
  const auto msg = to_image_msg(img, 12.25, "camera");
  EXPECT_EQ(msg.encoding(), "rgb8");
  EXPECT_EQ(msg.step(), 21u);
  EXPECT_DOUBLE_EQ(to_seconds(msg.header().stamp()), 12.25);
  const ImageDecode back = from_image_msg(msg);
  ASSERT_TRUE(back.image) << back.error;
  EXPECT_EQ(*back.image, img);
}

TEST(Ros2Convert, Bgr8WithPaddedRowsBecomesRgb) {
  sensor_msgs::msg::Image m;
  m.width(2);
  m.height(2);
  m.encoding("bgr8");
  m.step(8);  // 6 bytes of pixels + 2 of padding per row
  m.data({1, 2, 3, 4, 5, 6, 0, 0, 7, 8, 9, 10, 11, 12, 0, 0});
  const ImageDecode d = from_image_msg(m);
  ASSERT_TRUE(d.image) << d.error;
  EXPECT_EQ(d.image->at(0, 0, 0), 3);
  EXPECT_EQ(d.image->at(0, 0, 2), 1);
  EXPECT_EQ(d.image->at(1, 1, 0), 12);
}

TEST(Ros2Convert, MalformedImagesAreRefusedWithTheReason) {
  auto msg = to_image_msg(gradient(4, 4), 0.0, "");
  msg.data().pop_back();
  ImageDecode d = from_image_msg(msg);
  EXPECT_FALSE(d.image);
  EXPECT_NE(d.error.find("height × step"), std::string::npos) << d.error;

  msg = to_image_msg(gradient(4, 4), 0.0, "");
  msg.step(8);  // shorter than a 12-byte row
  d = from_image_msg(msg);
  EXPECT_FALSE(d.image);
  EXPECT_NE(d.error.find("shorter than a row"), std::string::npos) << d.error;

  msg = to_image_msg(gradient(4, 4), 0.0, "");
  msg.encoding("16UC1");
  EXPECT_FALSE(from_image_msg(msg).image);

  msg.encoding("rgb8");
  msg.height(0);
  EXPECT_FALSE(from_image_msg(msg).image);

  // A huge claimed size with little data: refused before any allocation.
  msg = to_image_msg(gradient(4, 4), 0.0, "");
  msg.width(100000);
  EXPECT_FALSE(from_image_msg(msg).image);
}

TEST(Ros2Convert, CompressedPngDecodesAndGarbageIsRefused) {
  sensor_msgs::msg::CompressedImage m;
  m.format("png");
  const std::string png = encode_png(gradient(6, 3));
  m.data(std::vector<std::uint8_t>(png.begin(), png.end()));
  ImageDecode d = from_compressed_msg(m);
  ASSERT_TRUE(d.image) << d.error;
  EXPECT_EQ(*d.image, gradient(6, 3));
  m.data({1, 2, 3});
  EXPECT_FALSE(from_compressed_msg(m).image);
  m.format("tiff");
  EXPECT_FALSE(from_compressed_msg(m).image);
}

TEST(Ros2Convert, CompressedMessagesRoundTripPngExactlyAndJpegClosely) {
  const Image image = gradient(32, 24);
  const auto png = to_compressed_msg(image, "png", 2.5, "front");
  EXPECT_EQ(png.format(), "png");
  EXPECT_EQ(png.header().frame_id(), "front");
  EXPECT_DOUBLE_EQ(to_seconds(png.header().stamp()), 2.5);
  ImageDecode d = from_compressed_msg(png);
  ASSERT_TRUE(d.image) << d.error;
  EXPECT_EQ(*d.image, image);
  const auto jpeg = to_compressed_msg(image, "jpeg", 0.0, "front", 95);
  EXPECT_EQ(jpeg.format(), "jpeg");
  d = from_compressed_msg(jpeg);
  ASSERT_TRUE(d.image) << d.error;
  ASSERT_EQ(d.image->pixels.size(), image.pixels.size());
  double error = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    error += std::abs(int(d.image->pixels[i]) - int(image.pixels[i]));
  }
  EXPECT_LT(error / static_cast<double>(image.pixels.size()), 8.0);  // lossy, but the picture
  EXPECT_THROW(to_compressed_msg(image, "tiff", 0.0, ""), Error);
}

TEST(Ros2Convert, OdometryRoundTripsThePlanarState) {
  const PlanarState s{1.5, -2.0, 2.5, 0.3, -0.7};
  const auto m = to_odometry(s, 3.0, "odom", "base_link");
  EXPECT_EQ(m.child_frame_id(), "base_link");
  const PlanarState back = from_odometry(m);
  EXPECT_DOUBLE_EQ(back.x, 1.5);
  EXPECT_DOUBLE_EQ(back.y, -2.0);
  EXPECT_NEAR(back.yaw, 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(back.v, 0.3);
  EXPECT_DOUBLE_EQ(back.omega, -0.7);
}

TEST(Ros2Convert, TimeSplitsIntoSecondsAndNanoseconds) {
  const auto t = to_time_msg(5.999999999);
  EXPECT_EQ(t.sec(), 5);
  EXPECT_EQ(t.nanosec(), 999999999u);
  EXPECT_EQ(to_time_msg(-1.0).sec(), 0);
  EXPECT_NEAR(to_seconds(to_time_msg(1234.5)), 1234.5, 1e-9);
}

}  // namespace
}  // namespace vla::ros2
