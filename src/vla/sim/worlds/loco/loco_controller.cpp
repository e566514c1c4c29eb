#include "vla/sim/worlds/loco/loco_controller.h"

#include <algorithm>
#include <string>
#include <vector>

#include "vla/core/error.h"

namespace vla::sim::loco {

GaitController GaitController::load(const std::filesystem::path& path) {
  MlpActor actor = MlpActor::load(path);
  if (actor.observation_dim() != kGaitObservationDim || actor.action_dim() != kGaitActionDim) {
    throw_bad_file(path.string() + ": a " + std::to_string(actor.observation_dim()) + " -> " +
                   std::to_string(actor.action_dim()) + " actor; the loco legs' controller maps " +
                   std::to_string(kGaitObservationDim) + " observations to " +
                   std::to_string(kGaitActionDim) + " actions");
  }
  return GaitController(std::move(actor));
}

GaitAction GaitController::act(const GaitObservation& observation) const {
  const std::vector<float> out =
      actor_.act(std::vector<float>(observation.begin(), observation.end()));
  GaitAction a{};
  std::copy(out.begin(), out.end(), a.begin());
  return a;
}

}  // namespace vla::sim::loco
