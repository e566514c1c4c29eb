// Benchmark suites in closed loop (sim/benchmark_suite.h): every episode of a world's suite
// (tabletop: "instruct", SimplerEnv-Instruct-style) driven by a policy or by the world's
// scripted expert, judged by the world's success rule, and summed up per category with Wilson
// 95 % intervals. The suite's categories and templates come from World::suite, so this file
// knows no world.
//
// An episode ends when the env ends it (the world's success test, a failure, or the step
// budget); success = World::judge on the final state. The expert run is the suite's sanity
// check: it executes the task the instruction resolves to, so it should succeed on nearly
// every episode, and a category where it does not has a bug in its tasks, not in a policy.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vla/core/image.h"
#include "vla/eval/closed_loop.h"
#include "vla/eval/wilson_interval.h"
#include "vla/policy/policy.h"
#include "vla/sim/benchmark_suite.h"
#include "vla/sim/world.h"

namespace vla::eval {

struct SuiteEvalConfig {
  std::string world;  // sim/registry.h; "" = the first listed
  std::string suite = "instruct";
  int episodes_per_template = 3;
  int templates_per_category = 0;  // 0 = all (SuiteRequest)
  // Only these of the suite's categories run and are reported ("" entries are not allowed;
  // empty = every category); a name the suite does not have is an error listing its categories.
  std::vector<std::string> categories;
  int episodes_per_class = 5;  // cued suites: per adversarial class (SuiteRequest)
  // EnvOptions::settings for every episode (tabletop: "bell_episode_s"), also handed to the
  // suite so it plans for the env the episodes run in.
  std::map<std::string, double> env_settings;
  // EnvOptions::speech_bank for every episode, also handed to the suite (tabletop "bell" then
  // adds adversarial_speech); "" = none.
  std::string speech_bank;
  // Optional cameras rendered in every episode (EnvOptions::extra_cameras, tabletop: "wrist");
  // run_suite_policy adds those the policy's cameras name.
  std::vector<std::string> extra_cameras;
  std::uint64_t seed = 0;  // the suite's seed stream and the policy's sampling
  int max_steps = 0;       // 0 = the world's budget
  int replan_every = 0;    // chunk rows executed before re-planning; 0 = the whole chunk
  // Think before acting (policy/thinking.h): the policy answers the instruction, then acts on
  // instruction + response; reasoning every think_every policy calls, cached in between.
  bool think = false;
  int think_every = 1;
  int latent_every = 1;  // latent-action caching: re-encode the prefix every N policy calls
  int image_width = 128, image_height = 128;
  int failure_gifs = 20;     // GIFs of the first this many failed episodes (0 = none)
  int gif_frame_every = 2;   // control steps per GIF frame
  int gif_max_frames = 200;  // per GIF

  template <class V>
  void visit(V& v) {
    v("world", world);
    v("suite", suite);
    v("episodes_per_template", episodes_per_template);
    v("templates_per_category", templates_per_category);
    v("categories", categories);
    v("episodes_per_class", episodes_per_class);
    v("env_settings", env_settings);
    v("speech_bank", speech_bank);
    v("extra_cameras", extra_cameras);
    v("seed", seed);
    v("max_steps", max_steps);
    v("replan_every", replan_every);
    v("think", think);
    v("think_every", think_every);
    v("latent_every", latent_every);
    v("image_width", image_width);
    v("image_height", image_height);
    v("failure_gifs", failure_gifs);
    v("gif_frame_every", gif_frame_every);
    v("gif_max_frames", gif_max_frames);
  }
  // Throws kBadConfig naming the field (and the world's suites for an unknown suite).
  void validate() const;
  const sim::World& sim_world() const;
};

struct SuiteEpisodeResult {
  std::string category, template_id, instruction;
  std::uint64_t seed = 0;
  bool held_out = false;  // a held-out paraphrase
  bool success = false, truncated = false;
  int steps = 0, rejected = 0;
  std::string gif;      // file name under failures/ when a GIF was kept, else ""
  std::string thought;  // think: the policy's first response in the episode (else "")
  // DriverStep::readout_error averaged over the episode's policy calls (empty when none had
  // one): how well the encoder localises on the frames the policy itself brings about.
  std::vector<double> readout_error;
  std::vector<sim::Subgoal> subgoals;  // World::judge's, at the episode's end
  // Cued suites (sim::BenchmarkSuite::cued): the cue's onset (< 0: none came), when the robot
  // first moved (< 0: never; see kMotionActionTolerance), and whether that was a false start
  // (before the cue, or at all without one).
  double cue_s = -1.0;
  double first_motion_s = -1.0;
  // Which rule saw that first motion: "target" (a commanded action beyond
  // kMotionActionTolerance from the hold pose) or "speed" (a joint faster than kMotionSpeed);
  // "" when the robot never moved.
  std::string first_motion_rule;
  bool false_start = false;
  bool positive() const { return cue_s >= 0; }
  // first motion − cue onset, for a positive episode that moved after the cue; else < 0.
  double reaction_s() const {
    return positive() && !false_start && first_motion_s >= 0 ? first_motion_s - cue_s : -1.0;
  }
};

// "Motion" in a cued suite: at a control step the robot moves when the action sent differs from
// the hold action at reset (World::hold_action: the arm's joint targets and gripper command, a
// twist base's zeros) by more than kMotionActionTolerance in any value (rad for joint targets,
// [0, 1] units for the gripper), or when, after the step, any value of World::motion's velocity
// exceeds kMotionSpeed (the arm: joint speeds, rad/s). The motion's time is the observation
// time the action was sent at. (The tabletop's own "moved" rule, 0.05 rad from the start on any
// joint, only fires a few ticks later, once the arm has travelled.)
inline constexpr double kMotionActionTolerance = 0.05;
inline constexpr double kMotionSpeed = 0.1;

// A rate over episodes with its Wilson 95 % interval (false starts of a group).
struct RateResult {
  std::string group;
  int episodes = 0, count = 0;
  Interval ci;
  double rate() const { return episodes > 0 ? double(count) / episodes : 0.0; }
};
RateResult rate_result(const std::string& group, int count, int episodes);

// A cued suite's cue metrics, from the episodes' results.
struct CueResult {
  RateResult positive_success;           // positives that succeeded (the world's rule)
  RateResult positive_false_starts;      // positives that moved before the cue
  RateResult negative_false_starts;      // negatives (no cue) that moved at all
  std::vector<RateResult> false_starts;  // per category, in the suite's order
  int reactions = 0;                     // positives with a reaction time
  double reaction_median_s = 0.0, reaction_p90_s = 0.0, reaction_max_s = 0.0;
};
CueResult cue_result(const std::vector<std::string>& categories,
                     const std::vector<SuiteEpisodeResult>& episodes);

struct CategoryResult {
  std::string category;
  int templates = 0, episodes = 0, successes = 0;
  Interval success_ci;  // Wilson, 95 %
  double mean_steps = 0.0;
  // Per subgoal name (first-seen order): how many of the episodes that have it reached it.
  std::vector<RateResult> subgoals;
  double success_rate() const { return episodes > 0 ? double(successes) / episodes : 0.0; }
};

struct FailureClip {
  std::size_t episode = 0;  // index into SuiteResult::episodes
  std::vector<Image> frames;
};

struct SuiteResult {
  SuiteEvalConfig config;
  std::string world, suite, description, success_rule;
  std::string driver;     // "expert" or the policy's head
  std::string interface;  // sim::to_string of the interface driven
  std::vector<sim::SuiteTemplate> templates;
  std::vector<SuiteEpisodeResult> episodes;
  std::vector<CategoryResult> categories;  // the suite's order
  CategoryResult overall;                  // category "all"
  std::vector<FailureClip> failures;       // the first failure_gifs failed episodes
  bool cued = false;                       // the suite's episodes wait for a cue
  CueResult cue;                           // cued suites only
  std::vector<std::string> notes;          // sim::BenchmarkSuite::notes (what was left out)
};

using SuiteProgress = std::function<void(int done, int total, const SuiteEpisodeResult&)>;

// Per category (in `categories` order) and overall ("all").
std::vector<CategoryResult> category_results(const std::vector<std::string>& categories,
                                             const std::vector<sim::SuiteTemplate>& templates,
                                             const std::vector<SuiteEpisodeResult>& episodes);
CategoryResult overall_result(const std::vector<SuiteEpisodeResult>& episodes, int templates);

// With any driver in the world's first (continuous) interface. `render` false runs without
// images (a driver that reads privileged state) and replays each failure that gets a GIF with
// them.
SuiteResult run_suite_with(const DriverFactory& make_driver, const std::string& driver_name,
                           bool render, const SuiteEvalConfig& config,
                           const SuiteProgress& on_episode = {});
// A continuous policy whose action_dim is the world's first interface's (a JSON-command policy
// is refused: suites drive the arm control step by step).
SuiteResult run_suite_policy(const policy::Policy& policy, const SuiteEvalConfig& config,
                             const SuiteProgress& on_episode = {});
// The world's scripted expert in its first interface.
SuiteResult run_suite_expert(const SuiteEvalConfig& config, const SuiteProgress& on_episode = {});

// Says from an observation whether the cue has come (a bell detector on Observation::audio).
using CueGate = std::function<bool(const Observation&)>;
// A cue-gated baseline: holds the robot still (the hold action at reset) until `heard` first
// says true, then hands over to the world's uncued expert (World::make_uncued_expert), which
// does the task from there whatever the episode — so the gate's false alarms become false
// starts. A gate that is always true is the impatient policy the false-start metric must catch.
SuiteResult run_suite_gated_expert(const CueGate& heard, const std::string& driver_name,
                                   const SuiteEvalConfig& config,
                                   const SuiteProgress& on_episode = {});

}  // namespace vla::eval
