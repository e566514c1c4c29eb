// DAgger (Ross, Gordon & Bagnell 2011) for twist policies in any world that takes twists (nav):
// the trained policy drives, the world's scripted twist expert (World::make_expert) labels every
// state the policy visits, and the episodes are stored in the expert episodes' format
// (episode_dataset.h), so the trainer aggregates them with the expert data through a data mix
// (docs/training.md). Cloned policies fail on states the expert never visits (compounding error);
// these episodes are exactly those states, each with the expert's way back.
//
// Deterministic and resumable like the expert recorder: episode i uses the reset seed
// mix_seed(seed, i) and target targets[i % n], the policy's sampling a seed derived from it,
// and a re-run over a directory appends only the missing indices. Its settings (the policy
// directory, beta, re-planning, stop rule) are stored in env_args["dagger"].
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vla/data/episode_dataset.h"
#include "vla/policy/policy.h"
#include "vla/sim/world.h"

namespace vla::collect {

struct DaggerOptions {
  int episodes = 10;  // total wanted in DIR (existing ones count)
  std::uint64_t seed = 0;
  std::vector<std::string> targets;  // cycled over the episodes; empty = the world's targets
  sim::EnvOptions env;               // the recording's extra cameras are added to it
  double beta = 0.0;                 // per step, chance that the expert's twist is executed instead
  int replan_every = 1;  // chunk rows the policy executes before it is asked again (0 = all)
  int max_steps = 0;     // episode budget in control steps (0 = the world's)
  // The episode also ends when the policy stops (as `vla eval` judges it): |v| and |omega|
  // under these for stop_hold_steps consecutive steps. Its last states are labelled too.
  double stop_speed_mps = 0.02;
  double stop_yaw_rate_rps = 0.05;
  int stop_hold_steps = 5;
  std::string policy_dir;                                           // recorded in env_args only
  std::function<void(int index, const data::Episode&)> on_episode;  // optional

  void validate() const;  // throws vla::Error (bad config) naming the field
};

// One DAgger episode in `env` (made by `world`; no file I/O). The policy must be a twist policy
// (action_dim 2) in eval mode. actions[t] is the expert's twist for states[t] / front[t];
// success is the env's.
data::Episode run_dagger_episode(const sim::World& world, sim::Env& env,
                                 const policy::Policy& policy, std::uint64_t seed,
                                 const std::string& target, const DaggerOptions& options);

// Appends the missing episodes to DIR and returns the number of episodes in it afterwards.
// Throws vla::Error (invalid argument) before anything is written when the world takes no
// twists or a target is unknown.
int record_dagger_episodes(const std::filesystem::path& dir, const sim::World& world,
                           const policy::Policy& policy, const DaggerOptions& options);

}  // namespace vla::collect
