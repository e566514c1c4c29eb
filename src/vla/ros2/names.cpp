#include "vla/ros2/names.h"

#include <cctype>

#include "vla/core/error.h"

namespace vla::ros2 {
namespace {

bool name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/';
}

}  // namespace

std::string dds_topic_name(const std::string& ros_topic) {
  std::string name = ros_topic;
  if (!name.empty() && name.front() == '/') name.erase(0, 1);
  const std::string quoted = "ROS 2 topic name '" + ros_topic + "'";
  if (name.empty()) throw_invalid_argument(quoted + " is empty");
  for (char c : name) {
    if (!name_char(c)) {
      throw_invalid_argument(quoted + " has '" + std::string(1, c) +
                             "': only letters, digits, '_' and '/' are allowed");
    }
  }
  if (name.find("//") != std::string::npos) throw_invalid_argument(quoted + " has '//'");
  if (name.back() == '/') throw_invalid_argument(quoted + " ends with '/'");
  for (std::size_t i = 0; i < name.size(); ++i) {
    const bool token_start = i == 0 || name[i - 1] == '/';
    if (token_start && std::isdigit(static_cast<unsigned char>(name[i])) != 0) {
      throw_invalid_argument(quoted + " has a token starting with a digit");
    }
  }
  return "rt/" + name;
}

std::string dds_type_name(const std::string& ros_type) {
  const std::size_t slash = ros_type.find('/');
  const std::string middle = "/msg/";
  if (slash == std::string::npos || ros_type.compare(slash, middle.size(), middle) != 0 ||
      slash == 0 || slash + middle.size() >= ros_type.size() ||
      ros_type.find('/', slash + middle.size()) != std::string::npos) {
    throw_invalid_argument("ROS 2 message type '" + ros_type + "' is not of the form pkg/msg/Type");
  }
  const std::string pkg = ros_type.substr(0, slash);
  const std::string type = ros_type.substr(slash + middle.size());
  return pkg + "::msg::dds_::" + type + "_";
}

QosProfile sensor_data_qos() {
  return {false, 5, false, "sensor_data"};
}
QosProfile default_qos() {
  return {true, 10, false, "default"};
}
QosProfile latched_qos() {
  return {true, 1, true, "latched"};
}

}  // namespace vla::ros2
