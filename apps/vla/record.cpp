// `vla record`: record datasets from a world's scripted expert — the seed-001 frame dataset
// (CSV + PNG, Table 4.1 composition by default), closed-loop episodes in HDF5, and/or the
// scene QA dataset (captions + visual QA from simulator state, CSV + PNG, resumable).
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <string>

#include "commands.h"
#include "vla/collect/dagger_recorder.h"
#include "vla/collect/episode_recorder.h"
#include "vla/collect/frame_recorder.h"
#include "vla/collect/json_dagger_recorder.h"
#include "vla/collect/qa_recorder.h"
#include "vla/core/error.h"
#include "vla/core/progress.h"
#include "vla/data/episode_dataset.h"
#include "vla/data/frame_dataset.h"
#include "vla/data/qa_dataset.h"
#include "vla/policy/heads/registry.h"
#include "vla/policy/policy.h"
#include "vla/sim/recording.h"
#include "vla/sim/registry.h"

namespace vla::app {
namespace {

// DAgger frames for a JSON-command policy (json_dagger_recorder.h), with a progress bar.
void record_json_dagger(const std::string& out, const sim::World& world,
                        const policy::Policy& policy, collect::JsonDaggerOptions options) {
  ProgressBar bar("dagger episodes", options.episodes);
  int successes = 0, frames = 0, corrected = 0, invalid = 0;
  options.on_episode = [&](int, const collect::JsonDaggerEpisode& e) {
    successes += e.success ? 1 : 0;
    frames += static_cast<int>(e.frames.size());
    corrected += e.corrected_stops;
    invalid += e.invalid_commands;
    bar.set_field("success", successes);
    bar.set_field("frames", frames);
    bar.advance();
  };
  const int total = collect::record_json_dagger_frames(out, world, policy, options);
  bar.finish();
  std::cout << "episodes in " << out << "/" << data::kFrameCsvName << ": " << total << " ("
            << frames << " new frames; " << successes << " new episodes reached the target, "
            << corrected << " wrong stops and " << invalid
            << " invalid commands overruled by the expert)\n";
}

// Expert episodes (episode_recorder.h), with a progress bar.
template <class Options>
void record_expert_episodes(const std::string& out, const sim::World& world,
                            const sim::EnvOptions& env, const Options& o) {
  collect::EpisodeRecorderOptions options;
  options.env = env;
  options.episodes = o.episodes;
  options.seed = o.seed;
  options.action_interface = sim::parse_action_interface(o.interface);
  options.noise = o.noise;
  options.targets = o.targets;
  options.stills = o.stills;
  options.stills_at_reset = o.stills_at_reset;
  ProgressBar bar(o.stills > 0 ? "still-frame episodes" : "episodes", o.episodes);
  int successes = 0;
  options.on_episode = [&](int, const data::Episode& e) {
    successes += e.success ? 1 : 0;
    bar.set_field("success", successes);
    bar.advance();
  };
  const int total = collect::record_episodes(out, world, options);
  bar.finish();
  std::cout << "episodes in " << out << "/" << data::kEpisodeIndexName << ": " << total << " ("
            << successes << " new successes)\n";
}

// A DAgger round: the policy at --dagger-policy drives, the world's expert labels every visited
// state (JSON policies: frames; twist policies: episodes).
template <class Options>
void record_dagger_round(const sim::World& world, const sim::EnvOptions& env_options, Options& o) {
  auto policy = policy::Policy::load(o.dagger_policy);
  const bool json_policy = policy::describe_head(policy->config().head).emits_commands;
  if (o.episodes == 0 || o.interface != (json_policy ? "json" : "twist") ||
      o.noise.fraction > 0.0) {
    throw CLI::ValidationError(
        "vla record", "--dagger-policy needs --episodes N, no --perturb, and --interface " +
                          std::string(json_policy ? "json" : "twist") + " for this policy (head " +
                          policy->config().head + ")");
  }
  if (json_policy) {
    collect::JsonDaggerOptions options;
    options.env = env_options;
    options.episodes = o.episodes;
    options.seed = o.seed;
    options.beta = o.dagger.beta;
    options.max_steps = o.dagger.max_steps;
    options.max_move_m = o.dagger_max_move_m;
    options.policy_dir = o.dagger_policy;
    if (!o.targets.empty()) options.targets = o.targets;
    record_json_dagger(o.out, world, *policy, options);
    return;
  }
  collect::DaggerOptions& options = o.dagger;
  options.env = env_options;
  options.episodes = o.episodes;
  options.seed = o.seed;
  options.policy_dir = o.dagger_policy;
  if (!o.targets.empty()) options.targets = o.targets;
  ProgressBar bar("dagger episodes", o.episodes);
  int successes = 0;
  options.on_episode = [&](int, const data::Episode& e) {
    successes += e.success ? 1 : 0;
    bar.set_field("policy success", successes);
    bar.advance();
  };
  const int total = collect::record_dagger_episodes(o.out, world, *policy, options);
  bar.finish();
  std::cout << "episodes in " << o.out << "/" << data::kEpisodeIndexName << ": " << total << " ("
            << successes << " new ones where the policy reached the target)\n";
}

// --setting NAME=VALUE, each a finite number; the world checks the names (make_env).
std::map<std::string, double> parse_settings(const std::vector<std::string>& items) {
  std::map<std::string, double> settings;
  for (const auto& item : items) {
    const auto eq = item.find('=');
    double value = 0.0;
    std::size_t used = 0;
    bool ok = eq != std::string::npos && eq > 0 && eq + 1 < item.size();
    if (ok) {
      try {
        value = std::stod(item.substr(eq + 1), &used);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || used != item.size() - eq - 1 || !std::isfinite(value)) {
      throw CLI::ValidationError("--setting", "'" + item + "' is not NAME=NUMBER");
    }
    if (!settings.emplace(item.substr(0, eq), value).second) {
      throw CLI::ValidationError("--setting", "'" + item.substr(0, eq) + "' is given twice");
    }
  }
  return settings;
}

struct RecordOptions {
  std::string task = "nav";
  std::string out;
  int frames = 0;
  std::optional<double> rotate_from_m;  // frames: the world's "rotate_from_m" setting
  int episodes = 0;
  int stills = 0;  // > 0: a still-frame set (collect::EpisodeRecorderOptions::stills)
  bool stills_at_reset = false;
  int qa = 0;
  int questions_per_image = 3;
  std::uint64_t seed = 0;
  std::string interface;  // empty: the world's recording default (nav: json)
  int width = 128, height = 128;
  bool held_out = false;
  collect::ExpertNoise noise;
  std::string dagger_policy;
  collect::DaggerOptions dagger;
  double dagger_max_move_m = 0.0;
  std::vector<std::string> targets;   // --targets / --family; empty = the world's
  std::vector<std::string> settings;  // --setting NAME=VALUE
  std::vector<std::string> cameras;   // --camera: optional cameras also recorded
};

// The DAgger round's flags (record_dagger_round).
void add_dagger_options(CLI::App* cmd, RecordOptions& o) {
  cmd->add_option("--dagger-policy", o.dagger_policy,
                  "nav DAgger: this policy checkpoint drives, the scripted expert labels every "
                  "state it visits (mix them into training with a data mix); a twist policy "
                  "gives episodes (HDF5), a JSON-command policy a frame dataset (CSV + PNG)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--dagger-beta", o.dagger.beta,
                  "DAgger: per-step chance that the expert's twist / command is executed instead")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--dagger-replan-every", o.dagger.replan_every,
                  "DAgger: chunk rows executed before the policy is asked again (0 = all)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--dagger-max-steps", o.dagger.max_steps,
                  "DAgger: control steps (JSON: commands) per episode (0 = the world's budget)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--dagger-max-move", o.dagger_max_move_m,
                  "DAgger, JSON policies: metres a move of the policy executes at most before it "
                  "is asked again (as vla eval --max-move; 0 = the whole move)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand(
      "record",
      "Record a frame dataset (CSV + PNG), expert episodes (HDF5) and/or scene QA (CSV + PNG)");
  cmd->add_option("--task", o->task, "world")
      ->check(CLI::IsMember(sim::world_names()))
      ->capture_default_str();
  cmd->add_option("--family", o->targets,
                  "tabletop: task families, cycled over episodes (default: all six; the same "
                  "list as --targets)");
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("--frames", o->frames,
                  "frame dataset size over all three targets, in Table 4.1 proportions "
                  "(default with no size flag: Table 4.1, 1050 frames)")
      ->check(CLI::Range(7, 1000000));
  cmd->add_option("--rotate-from", o->rotate_from_m,
                  "nav frames: nearest camera distance (m) of the rotate-left/right frames, in "
                  "[0.2, 3.5] (default 0.7 keeps the seed-size set as recorded so far; nearer adds "
                  "off-centre views close to the target)");
  cmd->add_option("--episodes", o->episodes,
                  "number of expert episodes wanted in OUT/episodes.hdf5 (resumes)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--stills", o->stills,
                  "expert episodes: keep only this many random steps of each (rendered on "
                  "demand; the expert runs without images), a still-frame set for the `stills` "
                  "data kind (vision pretraining on many scenes)")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--stills-at-reset", o->stills_at_reset,
                "with --stills 1: keep each episode's reset frame (the arm at home) instead of a "
                "random step");
  cmd->add_option("--qa", o->qa,
                  "number of scene QA rows wanted in OUT/qa.csv (captions and visual QA from "
                  "simulator state; resumes)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--questions-per-image", o->questions_per_image,
                  "QA rows per rendered scene (a recording keeps the value it started with)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "base seed")->capture_default_str();
  cmd->add_option("--interface", o->interface,
                  "episode action interface (nav: json or twist; default: the world's, nav json)");
  cmd->add_option("--perturb", o->noise.fraction,
                  "twist episodes: share perturbed by bursts of noise on the executed twist while "
                  "the expert's label is kept (DART-style recovery data)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--perturb-omega", o->noise.omega_std_rps,
                  "perturbation: std of the yaw-rate offset, rad/s")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  add_dagger_options(cmd, *o);
  cmd->add_option("--targets", o->targets,
                  "episodes (expert or DAgger): targets cycled over the episodes, "
                  "comma-separated (default: the world's; nav: ball, medkit, trash_bin)")
      ->delimiter(',');
  cmd->add_option("--width", o->width, "camera width")->check(CLI::Range(8, 1024));
  cmd->add_option("--height", o->height, "camera height")->check(CLI::Range(8, 1024));
  cmd->add_option("--setting", o->settings,
                  "the world's own setting NAME=VALUE over its default, repeatable (nav: "
                  "max_command_steps, stop_radius_m; tabletop: bell_episode_s, max_episode_s, "
                  "graspables, privileged_state); "
                  "kept with the dataset, so a resume with another value is refused");
  cmd->add_option("--camera", o->cameras,
                  "also record this optional camera, repeatable (tabletop: wrist); train on it "
                  "with policy.cameras, and suite evaluation renders it for such a policy");
  cmd->add_flag("--held-out", o->held_out,
                "frame instructions and QA questions from the held-out paraphrases (tabletop QA: "
                "also held-out scenes, with one held-out object-colour pair each)");
  cmd->callback([o] {
    const sim::World& world = sim::find_world(o->task);
    sim::EnvOptions env_options;
    env_options.image_width = o->width;
    env_options.image_height = o->height;
    env_options.settings = parse_settings(o->settings);
    env_options.extra_cameras = o->cameras;
    collect::FrameRecorderOptions frames;
    frames.frames = o->frames;
    frames.seed = o->seed;
    frames.held_out_instructions = o->held_out;
    if (o->rotate_from_m) frames.settings["rotate_from_m"] = *o->rotate_from_m;
    frames.env = env_options;
    bool has_frames = false;
    try {  // what the world does not know is a usage error (exit 2)
      for (const auto& t : o->targets) world.check_target(t);
      world.check_optional_cameras(o->cameras);
      if (o->interface.empty()) {
        o->interface = sim::to_string(world.recording().default_interface(world));
      }
      world.features().action(sim::parse_action_interface(o->interface));
      if (!env_options.settings.empty()) {  // the world refuses a name it does not take
        sim::EnvOptions check = env_options;
        check.render = false;
        world.make_env(check);
      }
      has_frames = world.recording().frame_set(frames) != nullptr;
    } catch (const Error& e) {
      throw CLI::ValidationError("vla record", e.what());
    }
    if (o->stills > 0 && (o->episodes == 0 || !o->dagger_policy.empty())) {
      throw CLI::ValidationError("--stills", "needs --episodes N (expert episodes, no DAgger)");
    }
    // With no size flag: the world's frame set, or else 10 expert episodes.
    const bool no_size = o->frames == 0 && o->episodes == 0 && o->qa == 0;
    if (no_size && !has_frames) o->episodes = 10;
    if (o->frames > 0 || (no_size && has_frames)) {
      ProgressBar bar("frames", world.recording().frame_set(frames)->size());
      frames.progress = [&bar](int, int) { bar.advance(); };
      const auto recorded = collect::record_frame_dataset(o->out, world, frames);
      bar.finish();
      std::cout << "wrote " << recorded.size() << " frames and " << data::kFrameCsvName << " to "
                << o->out << "\n";
    }
    if (!o->dagger_policy.empty()) return record_dagger_round(world, env_options, *o);
    if (o->episodes > 0) record_expert_episodes(o->out, world, env_options, *o);
    if (o->qa > 0) {
      collect::QaRecorderOptions options;
      options.env = env_options;
      options.examples = o->qa;
      options.questions_per_image = o->questions_per_image;
      options.seed = o->seed;
      options.held_out_questions = o->held_out;
      ProgressBar bar("qa rows", o->qa);
      // `done` counts rows already on disk too, so a resumed run jumps to where it was.
      options.progress = [&bar](int done, int) { bar.advance(done - bar.done()); };
      const int total = collect::record_qa_dataset(o->out, world, options);
      bar.finish();
      std::cout << "QA rows in " << o->out << "/" << data::kQaCsvName << ": " << total << "\n";
    }
  });
}

}  // namespace vla::app
