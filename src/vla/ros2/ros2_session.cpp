#include "vla/ros2/ros2_session.h"

#include "vla/core/log.h"

namespace vla::ros2 {

std::shared_ptr<runtime::Session> make_ros2_session(const runtime::RuntimeConfig& config,
                                                    Ros2RobotConfig robot_config,
                                                    std::shared_ptr<runtime::ActionSource> source) {
  robot_config.control_hz = config.executor.control_hz;
  robot_config.validate();
  auto robot = std::make_shared<Ros2Robot>(robot_config);
  auto session = std::make_shared<runtime::Session>(config, robot, std::move(source));
  // Weak: an instruction arriving while the session is being destroyed finds nothing to call.
  std::weak_ptr<runtime::Session> weak = session;
  robot->set_instruction_handler([weak](const std::string& text) {
    if (auto s = weak.lock()) {
      log::info("ros2: instruction '{}'", text);
      s->set_instruction(text);
    }
  });
  return session;
}

}  // namespace vla::ros2
