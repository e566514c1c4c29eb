// Records closed-loop expert episodes of any world (sim/world.h) into an episode dataset
// (HDF5): the world's expert (World::make_expert) acts, its Recording (sim/recording.h) says
// what is stored beside images, state and the action (nav: depth in millimetres and the JSON
// command's numbers; tabletop: timestamps, the delta action spaces, annotations and sound).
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
#include <optional>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/sim/recording.h"
#include "vla/sim/world.h"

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
  std::vector<std::string> targets;  // cycled over the episodes; empty = the world's targets
  // Empty = the world's recording default (nav: json; tabletop: joint_position).
  std::optional<sim::ActionInterface> action_interface;
  sim::EnvOptions env;  // the recording's extra cameras are added to it
  ExpertNoise noise;    // twist episodes only
  // > 0: a still-frame set (the policy's `stills` data, vision pretraining). Each episode keeps
  // only this many of its steps, drawn uniformly without repeats (all of them when it is
  // shorter), with their states and labels. The expert runs without rendering, so a scene costs
  // its physics and these few renders, not a frame per step: many more scenes per hour.
  int stills = 0;
  // With stills == 1: keep each episode's reset frame (step 0: the arm at home, before the
  // expert has moved) instead of a random step. Such frames say nothing about where the object
  // is through the arm's pose, which the expert's later frames do (docs/experiments/instruct.md).
  bool stills_at_reset = false;
  std::function<void(int index, const data::Episode&)> on_episode;  // optional
};

// Runs one expert episode of `world` in `env` (made by it; no file I/O). With `noise_seed` set,
// a twist episode is perturbed by `noise` (see above), its bursts drawn from that seed and
// clamped to the world's twist limits.
data::Episode run_expert_episode(const sim::World& world, sim::Env& env, std::uint64_t seed,
                                 const std::string& target, sim::ActionInterface interface,
                                 const ExpertNoise& noise = {},
                                 std::optional<std::uint64_t> noise_seed = std::nullopt);

// Runs one expert episode of `world` in `env`, which renders no observations
// (EnvOptions::render false), twice with the same seed: once to learn its length T, once to
// keep `stills` of its T steps (drawn from `pick_seed`) with every camera that `cameras` names
// rendered on demand at its size. The kept frames are the ones run_expert_episode would have
// stored at those steps. `at_reset` (stills == 1): step 0, in one run.
data::Episode run_still_frames(const sim::World& world, sim::Env& env, std::uint64_t seed,
                               const std::string& target, sim::ActionInterface interface,
                               int stills, std::uint64_t pick_seed,
                               const std::vector<sim::CameraFeature>& cameras,
                               bool at_reset = false);

// The RGB cameras an env made with `options` renders into its observations, at their sizes
// (depth cameras are left out: a still-frame set stores no depth).
std::vector<sim::CameraFeature> rendered_cameras(const sim::World& world,
                                                 const sim::EnvOptions& options);

// Returns the number of episodes in DIR afterwards. Throws vla::Error before anything is
// written for bad noise settings, an unknown target, an interface the world does not take or
// an env setting it does not know.
int record_episodes(const std::filesystem::path& dir, const sim::World& world,
                    const EpisodeRecorderOptions& options);

// How every episode recorder stores the frame an action was chosen from: the cameras the
// world's recording stores (obs "front" in Episode::front, the others in Episode::cameras) and
// its depth in millimetres, when the frame was rendered.
void append_frame(data::Episode& e, const Observation& obs, const sim::Env& env,
                  const sim::Recording& recording);

// `options` with the recording's extra cameras added (what every recorder makes its env with).
sim::EnvOptions recording_env_options(const sim::World& world, sim::EnvOptions options);

}  // namespace vla::collect
