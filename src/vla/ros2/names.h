// ROS 2 names on the DDS wire, as rmw_fastrtps maps them, and the QoS profiles libvla uses.
//
//   ROS topic  /cmd_vel, cmd_vel, /camera/image_raw  →  DDS topic  rt/cmd_vel, rt/camera/image_raw
//   ROS type   std_msgs/msg/String                   →  DDS type   std_msgs::msg::dds_::String_
//
// Topic names here are relative to the root namespace (libvla nodes have no namespace or
// remapping): a leading '/' is optional. QoS profiles follow rclcpp's: sensor data (best effort,
// keep last 5, volatile) for camera and state streams; the default profile (reliable, keep last
// 10, volatile) for commands, instructions and JSON commands. DDS-free, so tests and the CLI can
// use it without Fast-DDS headers.
#pragma once

#include <string>

namespace vla::ros2 {

// "rt/<name>"; throws vla::Error (invalid argument) naming the problem when `ros_topic` is not a
// valid ROS 2 topic name (empty, a character other than [A-Za-z0-9_/], "//", a trailing '/',
// a token starting with a digit, or "~"/substitutions, which need a node namespace).
std::string dds_topic_name(const std::string& ros_topic);

// "pkg/msg/Type" → "pkg::msg::dds_::Type_"; throws vla::Error on anything not of that shape.
std::string dds_type_name(const std::string& ros_type);

struct QosProfile {
  bool reliable = true;
  int depth = 10;                // KEEP_LAST history depth (bounds every queue on the path)
  bool transient_local = false;  // late joiners get the last `depth` samples
  std::string name;              // for logs and docs
};

QosProfile sensor_data_qos();  // rclcpp::SensorDataQoS: best effort, keep last 5, volatile
QosProfile default_qos();      // rclcpp::QoS(10): reliable, keep last 10, volatile
// Like ROS 2's "latched" topics (robot_description, map): reliable, keep last 1, transient local.
QosProfile latched_qos();

}  // namespace vla::ros2
