#include "serve_teleop.h"

#include "vla/core/config_json.h"
#include "vla/runtime/session_recorder.h"
#include "vla/sim/world.h"

namespace vla::app {

std::vector<std::string> teleop_overrides(const std::vector<std::string>& user) {
  std::vector<std::string> out = {"scheduler.blend=none", "executor.refresh_interval_s=0.04",
                                  "robot.max_steps=30000"};
  out.insert(out.end(), user.begin(), user.end());
  return out;
}

std::shared_ptr<runtime::TeleopSource> make_teleop_source(const runtime::RuntimeConfig& config) {
  runtime::TeleopConfig teleop;
  teleop.dt_s = 1.0 / config.executor.control_hz;
  return std::make_shared<runtime::TeleopSource>(config.sim_world(), teleop);
}

std::string attach_teleop_recorder(runtime::Session& session, runtime::TeleopSource& source,
                                   const runtime::RuntimeConfig& config, const std::string& dir) {
  const sim::ActionSpace& first = config.sim_world().features().actions.front();
  runtime::RecorderSpec spec;
  spec.dir = dir.empty() ? std::string(kDefaultRecordingDir) : dir;
  spec.env_args = {{"env_name", config.world},
                   {"source", "vla serve --teleop"},
                   {"runtime", config::to_json(config)}};
  spec.action_interface = sim::to_string(first.interface);
  spec.action_dim = first.dim();
  spec.position_actions = first.interface != sim::ActionInterface::kTwist;
  auto recorder = std::make_shared<runtime::SessionRecorder>(spec);
  runtime::attach_recorder(session, recorder);
  source.set_recorder(recorder);
  return spec.dir.string();
}

}  // namespace vla::app
