// ROS 2 naming on the wire: topic and type names as rmw_fastrtps maps them, the QoS profiles,
// and the names the generated type support registers.
#include "vla/ros2/names.h"

#include <gtest/gtest.h>

#include "builtin_interfaces/msg/DurationPubSubTypes.h"
#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/HeaderPubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"
#include "vla/core/error.h"

namespace vla::ros2 {
namespace {

TEST(Ros2Names, TopicsGetTheRtPrefix) {
  EXPECT_EQ(dds_topic_name("cmd_vel"), "rt/cmd_vel");
  EXPECT_EQ(dds_topic_name("/cmd_vel"), "rt/cmd_vel");
  EXPECT_EQ(dds_topic_name("/camera/image_raw"), "rt/camera/image_raw");
}

TEST(Ros2Names, InvalidTopicsAreRefused) {
  for (const char* bad : {"", "/", "a//b", "a/", "9lives", "a/9b", "a b", "~/x", "a-b"}) {
    EXPECT_THROW(dds_topic_name(bad), Error) << bad;
  }
}

TEST(Ros2Names, TypesGetTheDdsModuleAndTrailingUnderscore) {
  EXPECT_EQ(dds_type_name("std_msgs/msg/String"), "std_msgs::msg::dds_::String_");
  EXPECT_EQ(dds_type_name("sensor_msgs/msg/Image"), "sensor_msgs::msg::dds_::Image_");
  EXPECT_THROW(dds_type_name("std_msgs/String"), Error);
  EXPECT_THROW(dds_type_name("std_msgs/msg/"), Error);
  EXPECT_THROW(dds_type_name("std_msgs/msg/a/b"), Error);
}

template <class PubSub>
std::string registered_name() {
  PubSub type;
  return type.getName();
}

TEST(Ros2Names, GeneratedTypesRegisterTheRos2Names) {
  EXPECT_EQ(registered_name<std_msgs::msg::StringPubSubType>(),
            dds_type_name("std_msgs/msg/String"));
  EXPECT_EQ(registered_name<std_msgs::msg::HeaderPubSubType>(),
            dds_type_name("std_msgs/msg/Header"));
  EXPECT_EQ(registered_name<sensor_msgs::msg::ImagePubSubType>(),
            dds_type_name("sensor_msgs/msg/Image"));
  EXPECT_EQ(registered_name<sensor_msgs::msg::CompressedImagePubSubType>(),
            dds_type_name("sensor_msgs/msg/CompressedImage"));
  EXPECT_EQ(registered_name<sensor_msgs::msg::JointStatePubSubType>(),
            dds_type_name("sensor_msgs/msg/JointState"));
  EXPECT_EQ(registered_name<geometry_msgs::msg::TwistPubSubType>(),
            dds_type_name("geometry_msgs/msg/Twist"));
  EXPECT_EQ(registered_name<nav_msgs::msg::OdometryPubSubType>(),
            dds_type_name("nav_msgs/msg/Odometry"));
  EXPECT_EQ(registered_name<trajectory_msgs::msg::JointTrajectoryPubSubType>(),
            dds_type_name("trajectory_msgs/msg/JointTrajectory"));
  EXPECT_EQ(registered_name<builtin_interfaces::msg::DurationPubSubType>(),
            dds_type_name("builtin_interfaces/msg/Duration"));
  EXPECT_EQ(registered_name<rosgraph_msgs::msg::ClockPubSubType>(),
            dds_type_name("rosgraph_msgs/msg/Clock"));
}

TEST(Ros2Names, QosProfilesMatchRclcpp) {
  const QosProfile sensor = sensor_data_qos();
  EXPECT_FALSE(sensor.reliable);
  EXPECT_EQ(sensor.depth, 5);
  EXPECT_FALSE(sensor.transient_local);
  const QosProfile commands = default_qos();
  EXPECT_TRUE(commands.reliable);
  EXPECT_EQ(commands.depth, 10);
  EXPECT_FALSE(commands.transient_local);
}

}  // namespace
}  // namespace vla::ros2
