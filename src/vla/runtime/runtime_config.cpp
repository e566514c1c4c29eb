#include "vla/runtime/runtime_config.h"

#include <cmath>

#include "vla/core/error.h"
#include "vla/sim/registry.h"

namespace vla::runtime {

const sim::World& RuntimeConfig::sim_world() const {
  try {
    return sim::find_world(world.empty() ? sim::world_names().front() : world);
  } catch (const Error& e) {
    throw_bad_config(std::string("runtime.world: ") + e.what());
  }
}

void RuntimeConfig::validate() const {
  const sim::World& w = sim_world();
  if (!target.empty()) {
    try {
      w.check_target(target);
    } catch (const Error& e) {
      throw_bad_config(std::string("runtime.target: ") + e.what());
    }
  }
  if (!(frame_hz > 0 && frame_hz <= 60)) throw_bad_config("runtime.frame_hz must be in (0, 60]");
  if (log_every < 1) throw_bad_config("runtime.log_every must be >= 1");
  robot.validate();
  executor.validate();
  safety.validate();
  scheduler.validate();
  if (std::abs(robot.control_hz - executor.control_hz) > 1e-9) {
    throw_bad_config(
        "runtime.robot.control_hz and runtime.executor.control_hz must be equal, so "
        "the simulation runs in real time");
  }
  if (!(executor.refresh_interval_s < safety.stale_timeout_s)) {
    throw_bad_config(
        "runtime.executor.refresh_interval_s must be shorter than "
        "runtime.safety.stale_timeout_s, or the stale timeout stops the robot "
        "between chunks");
  }
}

}  // namespace vla::runtime
