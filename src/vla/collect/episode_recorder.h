// Records closed-loop expert episodes of the `nav` world into an episode dataset (HDF5).
// Resumable: episode i always uses seed mix_seed(seed, i) and target targets[i % n], and a
// re-run starts at the first index not yet on disk.
//
// Perturbed episodes (DART-style noise injection, twist interface only): a clean expert only
// ever visits states on its own path, so a cloned policy that drifts off it has never seen how
// to recover. In a perturbed episode, bursts of noise are added to the twist that is EXECUTED,
// while the label stored is still the expert's twist for the state actually reached; the data
// then shows the way back from the states a policy's errors lead to.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/sim/env.h"
#include "vla/sim/worlds/nav/nav_env.h"

namespace vla::collect {

struct ExpertNoise {
  double fraction = 0.0;       // share of episodes perturbed (episode i is when its draw < this)
  double burst_prob = 0.08;    // per control step, chance that a burst starts
  int burst_steps = 6;         // control steps a burst lasts (its offset is held)
  double v_std_mps = 0.15;     // offset added to the executed forward speed
  double omega_std_rps = 0.8;  // offset added to the executed yaw rate
  template <class V>
  void visit(V& v) {
    v("fraction", fraction);
    v("burst_prob", burst_prob);
    v("burst_steps", burst_steps);
    v("v_std_mps", v_std_mps);
    v("omega_std_rps", omega_std_rps);
  }
  void validate() const;  // throws vla::Error (bad config) naming the field
};

struct EpisodeRecorderOptions {
  int episodes = 10;  // total wanted in DIR (existing ones count)
  std::uint64_t seed = 0;
  std::vector<std::string> targets = {"ball", "medkit", "trash_bin"};
  sim::ActionInterface action_interface = sim::ActionInterface::kJsonCommand;
  sim::nav::NavConfig env;
  ExpertNoise noise;
  std::function<void(int index, const data::Episode&)> on_episode;  // optional
};

// Runs one expert episode (no file I/O). With `noise_seed` set, the twist episode is perturbed
// by `noise` (see above), its bursts drawn from that seed.
data::Episode run_expert_episode(sim::nav::NavEnv& env, std::uint64_t seed,
                                 const std::string& target, sim::ActionInterface interface,
                                 const ExpertNoise& noise = {},
                                 std::optional<std::uint64_t> noise_seed = std::nullopt);

// Returns the number of episodes in DIR afterwards.
int record_episodes(const std::filesystem::path& dir, const EpisodeRecorderOptions& options);

// How every nav recorder stores the frame an action was chosen from: obs's front image and
// the env's depth image of that frame in millimetres (clamped to uint16), when rendered.
void append_nav_frame(data::Episode& e, const Observation& obs, const sim::nav::NavEnv& env);

// The "env_kwargs" of a nav dataset's env_args: the settings that decide what was recorded.
nlohmann::json nav_env_kwargs(const sim::nav::NavConfig& env);

}  // namespace vla::collect
