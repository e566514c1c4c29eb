// GaitController: runs a trained low-level controller (the actor that `vla train --task loco
// --recipe lmo` exports as actor.safetensors; sim/mlp_actor.h reads it) inside the simulator,
// without libtorch, at 50 Hz: the loco world's loco_command interface walks through it.
#pragma once

#include <filesystem>

#include "vla/sim/mlp_actor.h"
#include "vla/sim/worlds/loco/loco_gait_io.h"

namespace vla::sim::loco {

class GaitController {
 public:
  // Throws vla::Error (bad file) naming the file and what is wrong: what MlpActor::load
  // refuses, or dimensions that are not this world's gait observation (kGaitObservationDim) and
  // action (kGaitActionDim).
  static GaitController load(const std::filesystem::path& path);

  GaitAction act(const GaitObservation& observation) const;

 private:
  explicit GaitController(MlpActor actor) : actor_(std::move(actor)) {}
  MlpActor actor_;
};

}  // namespace vla::sim::loco
