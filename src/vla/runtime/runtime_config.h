// RuntimeConfig: everything a deployed session needs, one plain struct with visit() (bound to
// YAML and `--set runtime.executor.control_hz=100` by vla/core/config.h) and validate().
#pragma once

#include <cstdint>
#include <string>

#include "vla/runtime/chunk_scheduler.h"
#include "vla/runtime/executor.h"
#include "vla/runtime/safety.h"
#include "vla/runtime/sim_robot.h"

namespace vla::sim {
class World;
}

namespace vla::runtime {

struct RuntimeConfig {
  std::string world;       // the simulated robot's world (sim/registry.h); "" = the first listed
  std::uint64_t seed = 0;  // layout of the first episode
  std::string target;      // its target; "" = the world's default (nav: medkit)
  double frame_hz = 15.0;  // camera frames the session renders for streaming
  std::string episode_log_dir;  // "" = no episode logging
  int log_every = 5;            // control ticks per logged sample (50 Hz / 5 = 10 Hz)
  SimRobotConfig robot;
  ExecutorConfig executor;
  SafetyConfig safety;
  SchedulerConfig scheduler;

  template <class V>
  void visit(V& v) {
    v("world", world);
    v("seed", seed);
    v("target", target);
    v("frame_hz", frame_hz);
    v("episode_log_dir", episode_log_dir);
    v("log_every", log_every);
    v("robot", robot);
    v("executor", executor);
    v("safety", safety);
    v("scheduler", scheduler);
  }
  // Throws kBadConfig naming the field (nested configs included; robot.control_hz must equal
  // executor.control_hz so the simulation runs in real time).
  void validate() const;
  // The world named by `world` (the registry's first when empty); throws kBadConfig listing
  // the known worlds.
  const sim::World& sim_world() const;
};

}  // namespace vla::runtime
