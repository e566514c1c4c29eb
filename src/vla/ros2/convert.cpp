#include "vla/ros2/convert.h"

#include <cmath>
#include <cstdint>
#include <exception>

#include "vla/core/error.h"

namespace vla::ros2 {
namespace {

struct Encoding {
  int channels = 0;
  bool swap_rb = false;
};

std::optional<Encoding> parse_encoding(const std::string& e) {
  if (e == "rgb8") return Encoding{3, false};
  if (e == "bgr8") return Encoding{3, true};
  if (e == "rgba8") return Encoding{4, false};
  if (e == "bgra8") return Encoding{4, true};
  if (e == "mono8" || e == "8UC1") return Encoding{1, false};
  if (e == "8UC3") return Encoding{3, false};
  return std::nullopt;
}

ImageDecode refuse(std::string why) {
  return {std::nullopt, std::move(why)};
}

}  // namespace

builtin_interfaces::msg::Time to_time_msg(double seconds) {
  builtin_interfaces::msg::Time t;
  if (!(seconds > 0)) return t;
  double whole = std::floor(seconds);
  auto nanos = static_cast<std::int64_t>(std::llround((seconds - whole) * 1e9));
  if (nanos >= 1000000000) {
    nanos -= 1000000000;
    whole += 1;
  }
  t.sec(static_cast<std::int32_t>(whole));
  t.nanosec(static_cast<std::uint32_t>(nanos));
  return t;
}

double to_seconds(const builtin_interfaces::msg::Time& time) {
  return static_cast<double>(time.sec()) + static_cast<double>(time.nanosec()) * 1e-9;
}

ImageDecode from_image_msg(const sensor_msgs::msg::Image& m) {
  const auto enc = parse_encoding(m.encoding());
  if (!enc) {
    return refuse("unsupported encoding '" + m.encoding() +
                  "' (rgb8, bgr8, rgba8, bgra8, mono8 are)");
  }
  if (m.width() == 0 || m.height() == 0 || m.width() > kMaxImageSide ||
      m.height() > kMaxImageSide) {
    return refuse("size " + std::to_string(m.width()) + "x" + std::to_string(m.height()) +
                  " outside [1, " + std::to_string(kMaxImageSide) + "]");
  }
  const std::uint64_t row = static_cast<std::uint64_t>(m.width()) * enc->channels;
  if (m.step() < row) {
    return refuse("step " + std::to_string(m.step()) + " is shorter than a row (" +
                  std::to_string(row) + " bytes)");
  }
  const std::uint64_t expected = static_cast<std::uint64_t>(m.height()) * m.step();
  if (m.data().size() != expected) {
    return refuse("data has " + std::to_string(m.data().size()) +
                  " bytes, height × step = " + std::to_string(expected));
  }
  const int w = static_cast<int>(m.width());
  const int h = static_cast<int>(m.height());
  Image out(w, h, 3);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = m.data().data() + static_cast<std::size_t>(y) * m.step();
    std::uint8_t* dst = out.row(y);
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = src + static_cast<std::size_t>(x) * enc->channels;
      if (enc->channels == 1) {
        dst[3 * x] = dst[3 * x + 1] = dst[3 * x + 2] = p[0];
      } else {
        dst[3 * x] = p[enc->swap_rb ? 2 : 0];
        dst[3 * x + 1] = p[1];
        dst[3 * x + 2] = p[enc->swap_rb ? 0 : 2];
      }
    }
  }
  return {std::move(out), ""};
}

ImageDecode from_compressed_msg(const sensor_msgs::msg::CompressedImage& m) {
  const std::string& f = m.format();
  const bool png = f.find("png") != std::string::npos;
  const bool jpeg = f.find("jpeg") != std::string::npos || f.find("jpg") != std::string::npos;
  if (!png && !jpeg) return refuse("unsupported compressed format '" + f + "' (jpeg, png are)");
  const std::string bytes(m.data().begin(), m.data().end());
  try {
    Image decoded =
        png ? decode_png(bytes, "CompressedImage") : decode_jpeg(bytes, "CompressedImage");
    if (decoded.channels != 3) {
      Image rgb(decoded.width, decoded.height, 3);
      for (int y = 0; y < decoded.height; ++y) {
        for (int x = 0; x < decoded.width; ++x) {
          for (int c = 0; c < 3; ++c) {
            rgb.at(x, y, c) = decoded.at(x, y, decoded.channels == 1 ? 0 : c);
          }
        }
      }
      decoded = std::move(rgb);
    }
    return {std::move(decoded), ""};
  } catch (const std::exception& e) {
    return refuse(std::string("compressed image does not decode: ") + e.what());
  }
}

sensor_msgs::msg::Image to_image_msg(const Image& image, double stamp_s,
                                     const std::string& frame_id) {
  sensor_msgs::msg::Image m;
  m.header().stamp(to_time_msg(stamp_s));
  m.header().frame_id(frame_id);
  m.height(static_cast<std::uint32_t>(image.height));
  m.width(static_cast<std::uint32_t>(image.width));
  m.encoding(image.channels == 1 ? "mono8" : image.channels == 4 ? "rgba8" : "rgb8");
  m.is_bigendian(0);
  m.step(static_cast<std::uint32_t>(image.width * image.channels));
  m.data(image.pixels);
  return m;
}

sensor_msgs::msg::CompressedImage to_compressed_msg(const Image& image, const std::string& format,
                                                    double stamp_s, const std::string& frame_id,
                                                    int jpeg_quality) {
  std::string bytes;
  if (format == "png") {
    bytes = encode_png(image);
  } else if (format == "jpeg") {
    bytes = encode_jpeg(image, jpeg_quality);
  } else {
    throw_invalid_argument("CompressedImage format must be 'png' or 'jpeg', got '" + format + "'");
  }
  sensor_msgs::msg::CompressedImage m;
  m.header().stamp(to_time_msg(stamp_s));
  m.header().frame_id(frame_id);
  m.format(format);
  m.data().assign(bytes.begin(), bytes.end());
  return m;
}

double yaw_from_quaternion(double x, double y, double z, double w) {
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

PlanarState from_odometry(const nav_msgs::msg::Odometry& m) {
  const auto& p = m.pose().pose();
  PlanarState s;
  s.x = p.position().x();
  s.y = p.position().y();
  s.yaw = yaw_from_quaternion(p.orientation().x(), p.orientation().y(), p.orientation().z(),
                              p.orientation().w());
  s.v = m.twist().twist().linear().x();
  s.omega = m.twist().twist().angular().z();
  return s;
}

nav_msgs::msg::Odometry to_odometry(const PlanarState& s, double stamp_s,
                                    const std::string& frame_id, const std::string& child_frame) {
  nav_msgs::msg::Odometry m;
  m.header().stamp(to_time_msg(stamp_s));
  m.header().frame_id(frame_id);
  m.child_frame_id(child_frame);
  auto& pose = m.pose().pose();
  pose.position().x(s.x);
  pose.position().y(s.y);
  pose.orientation().z(std::sin(s.yaw / 2));
  pose.orientation().w(std::cos(s.yaw / 2));
  m.twist().twist().linear().x(s.v);
  m.twist().twist().angular().z(s.omega);
  return m;
}

geometry_msgs::msg::Twist to_twist(double v, double omega) {
  geometry_msgs::msg::Twist t;
  t.linear().x(v);
  t.angular().z(omega);
  return t;
}

std_msgs::msg::String to_string_msg(const std::string& text) {
  std_msgs::msg::String m;
  m.data(text);
  return m;
}

}  // namespace vla::ros2
