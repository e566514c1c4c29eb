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
  std::uint64_t seed = 0;          // the suite's seed stream and the policy's sampling
  int max_steps = 0;               // 0 = the world's budget
  int replan_every = 0;            // chunk rows executed before re-planning; 0 = the whole chunk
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
    v("seed", seed);
    v("max_steps", max_steps);
    v("replan_every", replan_every);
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
  std::string gif;  // file name under failures/ when a GIF was kept, else ""
};

struct CategoryResult {
  std::string category;
  int templates = 0, episodes = 0, successes = 0;
  Interval success_ci;  // Wilson, 95 %
  double mean_steps = 0.0;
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

}  // namespace vla::eval
