// Conversions between ROS 2 messages (generated from idl/) and libvla types. Internal to the
// module (it includes generated headers); everything that crosses the wire is validated here.
//
// Images: sensor_msgs/Image with encoding rgb8, bgr8, rgba8, bgra8 or mono8 (8-bit only) becomes
// an RGB vla::Image; a message whose data length is not height × step, whose step is shorter
// than a row, or whose size is beyond kMaxImageSide is rejected with the reason (never a crash,
// never a partial copy). CompressedImage: "jpeg"/"png" formats (ROS' "rgb8; jpeg compressed
// bgr8" included), decoded by vla/core/image.h with its header size check.
#pragma once

#include <optional>
#include <string>

#include "builtin_interfaces/msg/Time.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CompressedImage.h"
#include "sensor_msgs/msg/Image.h"
#include "std_msgs/msg/String.h"
#include "vla/core/image.h"

namespace vla::ros2 {

inline constexpr int kMaxImageSide = 8192;

builtin_interfaces::msg::Time to_time_msg(double seconds);  // negative times clamp to 0
double to_seconds(const builtin_interfaces::msg::Time& time);

// The conversion or why it was refused.
struct ImageDecode {
  std::optional<Image> image;
  std::string error;
};
ImageDecode from_image_msg(const sensor_msgs::msg::Image& message);
ImageDecode from_compressed_msg(const sensor_msgs::msg::CompressedImage& message);
// An RGB (or gray, or RGBA) image as rgb8 / mono8 / rgba8, step = width × channels.
sensor_msgs::msg::Image to_image_msg(const Image& image, double stamp_s,
                                     const std::string& frame_id);
// `format` "png" (lossless: decodes to the same pixels) or "jpeg" (quality `jpeg_quality`), the
// format strings ROS' compressed image_transport writes; throws vla::Error on any other format.
sensor_msgs::msg::CompressedImage to_compressed_msg(const Image& image, const std::string& format,
                                                    double stamp_s, const std::string& frame_id,
                                                    int jpeg_quality = 90);

double yaw_from_quaternion(double x, double y, double z, double w);

// Planar base state in libvla's nav layout [x, y, yaw, v, omega] from Odometry (v = body
// linear.x, omega = angular.z), and back.
struct PlanarState {
  double x = 0, y = 0, yaw = 0, v = 0, omega = 0;
};
PlanarState from_odometry(const nav_msgs::msg::Odometry& message);
nav_msgs::msg::Odometry to_odometry(const PlanarState& state, double stamp_s,
                                    const std::string& frame_id, const std::string& child_frame);

geometry_msgs::msg::Twist to_twist(double v, double omega);

std_msgs::msg::String to_string_msg(const std::string& text);

}  // namespace vla::ros2
