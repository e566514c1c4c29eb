// A runtime::Session over a ROS 2 robot: what `vla serve --robot ros2` runs. The robot's
// instruction topic feeds Session::set_instruction, so a ROS 2 stack can start and retask the
// policy without the web UI. DDS-free header.
#pragma once

#include <memory>

#include "vla/ros2/ros2_robot.h"
#include "vla/runtime/action_source.h"
#include "vla/runtime/runtime_config.h"
#include "vla/runtime/session.h"

namespace vla::ros2 {

// `robot.control_hz` is taken from config.executor.control_hz (the rate apply() comes at).
// Throws vla::Error (bad config, or DDS refusing the domain).
std::shared_ptr<runtime::Session> make_ros2_session(const runtime::RuntimeConfig& config,
                                                    Ros2RobotConfig robot,
                                                    std::shared_ptr<runtime::ActionSource> source);

}  // namespace vla::ros2
