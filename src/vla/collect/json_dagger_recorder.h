// DAgger (Ross, Gordon & Bagnell 2011) for JSON-command policies in any world that takes seed
// 001's text commands (nav): the trained JSON policy drives, one command per step, and the
// world's JSON expert (World::make_expert; nav: seed 001's labelling rule) labels every state it
// visits. The states are stored as a frame dataset
// (frame_dataset.h: PNGs + labels.csv), the format the JSON recipe already trains on, so a data
// mix adds them beside the scripted frames (docs/training.md).
//
// Why: the scripted frames are placed by geometry (stop frames centred, rotate frames from
// 0.7 m out), so a policy driving itself meets views no frame shows, above all the target near
// and off-centre, where it stops without facing it. These frames are those views, each with the
// command that recovers.
//
// When the policy says stop ("move 0.0") and the expert does not, the expert's command is
// executed instead and the episode goes on (the stop frame is still labelled): a wrong stop would
// otherwise end the episode at the first mistake. An invalid command is replaced the same way.
//
// Deterministic and resumable: episode i uses the reset seed mix_seed(seed, i), target
// targets[i % n] and the training paraphrases; its frames are named dagger_<i>_<step>.png, and
// labels.csv is rewritten (atomically) after each episode, so a re-run over DIR appends only the
// episodes not yet in it. The settings are kept in DIR/dagger.json; a re-run with others is
// refused.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vla/data/frame_dataset.h"
#include "vla/policy/policy.h"
#include "vla/sim/world.h"

namespace vla::collect {

inline constexpr const char* kJsonDaggerSettingsName = "dagger.json";

struct JsonDaggerEpisode {
  std::vector<data::FrameRecord> frames;  // one per visited state, labelled by the expert
  bool success = false;                   // the env's verdict at the end
  int corrected_stops = 0;                // policy stops the expert overruled
  int invalid_commands = 0;               // policy outputs that were not a valid command
};

struct JsonDaggerOptions {
  int episodes = 10;  // total wanted in DIR (existing ones count)
  std::uint64_t seed = 0;
  std::vector<std::string> targets;  // cycled over the episodes; empty = the world's targets
  sim::EnvOptions env;
  double beta = 0.0;        // per step, chance that the expert's command is executed instead
  int max_steps = 0;        // commands per episode (0 = the world's budget)
  double max_move_m = 0.0;  // the policy's moves execute at most this far (0 = whole; --max-move)
  std::string policy_dir;   // recorded in dagger.json only
  // Optional, after each new episode: its index and what it added.
  std::function<void(int index, const JsonDaggerEpisode&)> on_episode;

  void validate() const;  // throws vla::Error (bad config) naming the field
};

// One episode in `env` (made by `world`; writes its PNGs of the world's first camera to
// images_dir, nothing else). The policy must have the JSON head and be in eval mode; `targets`
// is the resolved task list.
JsonDaggerEpisode run_json_dagger_episode(const sim::World& world, sim::Env& env,
                                          const policy::Policy& policy, int index,
                                          const std::vector<std::string>& targets,
                                          const JsonDaggerOptions& options,
                                          const std::filesystem::path& images_dir);

// Appends the missing episodes to DIR and returns the number of episodes in it afterwards.
// Throws vla::Error (invalid argument) before anything is written when the world takes no text
// commands or a target is unknown.
int record_json_dagger_frames(const std::filesystem::path& dir, const sim::World& world,
                              const policy::Policy& policy, const JsonDaggerOptions& options);

}  // namespace vla::collect
