// Closed-loop evaluation in any world (sim/world.h, `world`): N seeded episodes per target, the
// policy (or the world's scripted expert) driving.
//
// Interfaces: a JSON-command policy (head "json") sends one command per env step; a continuous
// policy's chunk rows (the world's first action interface: nav [v m/s, omega rad/s], tabletop
// joint targets) are executed one per env step, re-planning after `replan_every` rows (0 = the
// whole chunk), optionally blended over the overlapping chunks (`blend`: ACT temporal
// ensembling, as the runtime's ChunkScheduler does in `vla serve`).
//
// An episode ends when the env ends it (its own success test or the step budget), or when the
// policy stops: a JSON "move 0.0" command, or `stop_hold_steps` consecutive twist actions under
// the stop speeds. Success = it ended before the budget ran out and the world's success rule
// holds (World::judge; nav: within arrival.radius_m of the named target facing it, arrival.h);
// wrong target = it ended at another target instead.
//
// Layouts: every scene (room, furniture, placements, lighting) is drawn from the reset seed.
// A "seen" layout reuses the seed the episode recorder gave its episode i (mix_seed(train_seed,
// i), target World::targets()[i % T]), so the policy trained on that very scene; an "unseen" layout
// uses a seed stream no recorder uses. With layouts = "both", episodes alternate seen/unseen.
// Paraphrases: "train" samples the instruction from the training paraphrases, "held_out" from
// the held-out ones (World::instructions); with held_out set every episode runs once per set with
// the same seed, so the two rows are paired.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/eval/arrival.h"
#include "vla/eval/wilson_interval.h"
#include "vla/policy/policy.h"
#include "vla/sim/drive_controller.h"
#include "vla/sim/world.h"

namespace vla::eval {

// Which episodes of the plan one process runs: those whose plan index % count == index
// (`vla eval --workers N`, shard_merge.h). Not a setting of the evaluation: results.json does
// not show it, and the merged shards equal the serial run.
struct EpisodeShard {
  int index = 0, count = 1;
};

struct ClosedLoopConfig {
  std::string world;  // sim/registry.h; "" = the first listed
  int episodes_per_target = 10;
  std::vector<std::string> targets;  // empty = every target of the world
  std::uint64_t seed = 0;            // unseen layouts and the policy's sampling
  std::uint64_t train_seed = 0;      // the episode recorder's seed (seen layouts)
  std::string layouts = "both";      // "both" | "seen" | "unseen"
  bool held_out = false;             // also run every episode with a held-out paraphrase
  int max_steps = 0;                 // 0 = the world's budget (40 commands / 600 control steps)
  int replan_every = 0;              // twist: chunk rows executed before re-planning; 0 = all
  // JSON: a move executes at most this far (m) before the policy is asked again; 0 = the whole
  // move. The JSON counterpart of replan_every: the policy re-looks before it has driven past
  // what a noisy distance estimate made of the target.
  double max_move_m = 0.0;
  double stop_speed_mps = 0.02;  // twist stop: |v| and |omega| under these ...
  double stop_yaw_rate_rps = 0.05;
  int stop_hold_steps = 5;  // ... for this many consecutive control steps
  // Twist policies: how the executed action is formed from the chunks (runtime/chunk_scheduler.h,
  // as `vla serve` executes them): "none" = the newest chunk's row; "ensemble" = ACT temporal
  // ensembling over every chunk that covers the step, weights exp(-ensemble_m · i).
  std::string blend = "none";
  double ensemble_m = 0.01;
  ArrivalCriteria arrival;
  int image_width = 128, image_height = 128;  // front camera
  int gif_episodes = 3;                       // episodes recorded for the report's GIF
  int gif_frame_every = 0;                    // 0 = 1 (json) or 5 (twist) steps per frame

  template <class V>
  void visit(V& v) {
    v("world", world);
    v("episodes_per_target", episodes_per_target);
    v("targets", targets);
    v("seed", seed);
    v("train_seed", train_seed);
    v("layouts", layouts);
    v("held_out", held_out);
    v("max_steps", max_steps);
    v("replan_every", replan_every);
    v("max_move_m", max_move_m);
    v("stop_speed_mps", stop_speed_mps);
    v("stop_yaw_rate_rps", stop_yaw_rate_rps);
    v("stop_hold_steps", stop_hold_steps);
    v("blend", blend);
    v("ensemble_m", ensemble_m);
    v("arrival", arrival);
    v("image_width", image_width);
    v("image_height", image_height);
    v("gif_episodes", gif_episodes);
    v("gif_frame_every", gif_frame_every);
  }
  EpisodeShard shard;  // not visited: see EpisodeShard
  // Not visited. When set it replaces the shard's round-robin: a plan index is run iff
  // claim(index) is true, asked in increasing order (EpisodeClaims::claims: dynamic hand-out
  // across local worker processes).
  std::function<bool(int)> claim;

  void validate() const;  // throws kBadConfig naming the field
  // The world named by `world` (the registry's first when empty); throws kBadConfig.
  const sim::World& sim_world() const;
  // This config as a result states it: the world's name, and its targets where none were named.
  ClosedLoopConfig resolved() const;
};

struct EpisodeResult {
  std::string target, instruction;
  std::string paraphrases;  // "train" | "held_out"
  std::string layout;       // "seen" | "unseen"
  std::string room;         // World::scene_name (nav: the room)
  std::uint64_t seed = 0;
  bool success = false;
  bool stopped = false;    // the policy stopped (or the env ended the episode on arrival)
  bool truncated = false;  // the step budget ran out
  bool wrong_target = false;
  std::string wrong_target_name;
  int steps = 0;       // env steps: commands (json) or control steps (twist)
  int collisions = 0;  // steps that ended in contact
  int rejected = 0;    // actions the env refused (malformed or out of range)
  double final_distance_m = 0.0, final_bearing_deg = 0.0;
};

struct GroupStats {
  std::string paraphrases, layout;  // "all" where not split
  int episodes = 0, successes = 0;
  Interval success_ci;  // Wilson, 95%
  double mean_steps = 0.0, mean_steps_success = 0.0;
  int collisions = 0, collision_episodes = 0, wrong_target = 0, rejected = 0;
  double success_rate() const { return episodes > 0 ? double(successes) / episodes : 0.0; }
  double wrong_target_rate() const { return episodes > 0 ? double(wrong_target) / episodes : 0.0; }
};

struct ClosedLoopResult {
  ClosedLoopConfig config;
  std::string interface;  // sim::to_string(ActionInterface): "json" | "twist" | ...
  std::vector<EpisodeResult> episodes;
  // all/all first, then per paraphrase set, per layout, and each (paraphrases, layout) pair.
  std::vector<GroupStats> groups;
  std::vector<Image> gif_frames;       // camera | top-down map, the first gif_episodes episodes
  std::vector<int> gif_frame_episode;  // the plan index of each gif frame's episode
  std::vector<int> episode_index;      // the plan index of each episode (0, 1, ... unsharded)
};

// One control step of a closed-loop episode, for per-step traces (`vla eval --trace`): the pose
// and goal view the driver acted on (World::trace_point), what it sent, and what the world's
// scripted expert would have sent there.
struct StepTrace {
  int episode = 0;  // index in the plan
  int step = 0;     // env steps before this one
  sim::Pose2 pose;
  struct Goal {
    bool visible = false;
    double distance_m = 0.0, bearing_rad = 0.0;
  } goal;
  double v = 0.0, omega = 0.0;                // continuous interfaces: the first two values
  double expert_v = 0.0, expert_omega = 0.0;  // continuous interfaces
  std::string command, expert_command;        // json interface
  bool collision = false;                     // this step ended in contact
};
using StepObserver = std::function<void(const StepTrace&)>;

// What drives the robot in one closed-loop episode: called with the env after every re-plan
// point, it returns the next JSON command (json interface) or the next action rows (the
// world's continuous interface, e.g. twists [v, omega]; executed up to replan_every of them
// before it is called again).
struct DriverStep {
  std::string command_text;               // json interface
  std::string thought;                    // the policy's reasoning (think-before-act), if any
  bool stop_command = false;              // json: the command is the seed's stop
  std::vector<std::vector<double>> rows;  // continuous interface, one row per env step
  // |auxiliary readout − privileged target| per target for this call's observation, in the
  // targets' units (a policy with PolicyConfig::aux_state_dims on observations that carry the
  // targets, e.g. the tabletop's privileged_state=1); empty otherwise.
  std::vector<double> readout_error;
};
using Driver = std::function<DriverStep(const sim::Env&, const Observation&)>;
// Makes the driver of one episode (fresh per-episode state) from the episode's reset seed.
using DriverFactory = std::function<Driver(std::uint64_t episode_seed)>;

// Aggregates the episodes matching (paraphrases, layout); "all" matches everything.
GroupStats aggregate(const std::vector<EpisodeResult>& episodes, const std::string& paraphrases,
                     const std::string& layout);
// The report's rows: all episodes, then per paraphrase set and per layout where there are two.
std::vector<GroupStats> report_groups(const ClosedLoopConfig& config,
                                      const std::vector<EpisodeResult>& episodes);

// `on_episode(done, total, result)` after every episode (progress bars).
// `on_step` after every env step (traces).
ClosedLoopResult run_closed_loop(
    const policy::Policy& policy, const ClosedLoopConfig& config,
    const std::function<void(int, int, const EpisodeResult&)>& on_episode = {},
    const StepObserver& on_step = {});

// The same plan and success rule with any driver: `json` picks the text-command interface
// (else the world's first), `render_depth` adds the front depth camera. run_closed_loop() is
// this with the policy.
ClosedLoopResult run_closed_loop_with(
    const DriverFactory& make_driver, bool json, bool render_depth, const ClosedLoopConfig& config,
    const std::function<void(int, int, const EpisodeResult&)>& on_episode = {},
    const StepObserver& on_step = {});

// The world's scripted expert (World::make_expert) under the same protocol, in the interface
// named `interface` ("twist", "json", "joint_position", ...). The ceiling a cloned policy can
// reach, and a check that the success rule matches what the expert data shows.
ClosedLoopResult run_closed_loop_expert(
    const std::string& interface, const ClosedLoopConfig& config,
    const std::function<void(int, int, const EpisodeResult&)>& on_episode = {},
    const StepObserver& on_step = {});

}  // namespace vla::eval
