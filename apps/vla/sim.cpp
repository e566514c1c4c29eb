// `vla sim`: run the scripted expert in a world and look at it — per-step log, saved camera
// frames, a top-down map with the path (nav), a GIF and the sound track as WAV (tabletop); or
// measure the expert over many seeds.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "commands.h"
#include "vla/audio/wav.h"
#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/sim/gif_writer.h"
#include "vla/sim/worlds/nav/nav_env.h"
#include "vla/sim/worlds/nav/nav_expert.h"
#include "vla/sim/worlds/nav/nav_model.h"
#include "vla/sim/worlds/nav/top_down_map.h"
#include "vla/sim/worlds/tabletop/tabletop_env.h"
#include "vla/sim/worlds/tabletop/tabletop_expert.h"
#include "vla/sim/worlds/tabletop/tabletop_instructions.h"

namespace vla::app {
namespace {

namespace fs = std::filesystem;
using sim::nav::NavEnv;

// Camera (scaled up to the map's height) left, map right.
Image side_by_side(const Image& camera, const Image& map) {
  const Image big = resize(camera, map.height * camera.width / camera.height, map.height);
  Image out(big.width + map.width, map.height, 3);
  for (int y = 0; y < out.height; ++y) {
    std::copy(big.row(y), big.row(y) + big.width * 3, out.row(y));
    std::copy(map.row(y), map.row(y) + map.width * 3, out.row(y) + big.width * 3);
  }
  return out;
}

char frame_name[64];
const char* numbered(const char* prefix, int i) {
  std::snprintf(frame_name, sizeof frame_name, "%s_%04d.png", prefix, i);
  return frame_name;
}

sim::StepResult expert_step(NavEnv& env) {
  if (env.task().action_interface == sim::ActionInterface::kJsonCommand) {
    return env.step(sim::Action::command(sim::nav::json_expert(env).to_json_text()));
  }
  const sim::Twist t = sim::nav::twist_expert(env);
  return env.step(sim::Action::twist(t.v, t.omega));
}

// Left and right images side by side (same height).
Image hstack(const Image& a, const Image& b) {
  Image out(a.width + b.width, a.height, 3);
  for (int y = 0; y < out.height; ++y) {
    std::copy(a.row(y), a.row(y) + a.width * 3, out.row(y));
    std::copy(b.row(y), b.row(y) + b.width * 3, out.row(y) + a.width * 3);
  }
  return out;
}

struct TabletopRun {
  std::uint64_t seed = 0;
  std::string family = "pick_place";
  std::string save_frames;
  int width = 128, height = 128;
  int evaluate = 0;
  bool wrist = false;
  bool quiet = false;
};

sim::StepResult tabletop_step(sim::tabletop::TabletopEnv& env,
                              sim::tabletop::TabletopExpert& expert) {
  return env.step(sim::Action::vector(expert.act(env).joint_position()));
}

// `vla sim --task tabletop`: one expert episode with frames, GIF and WAV, or the success rate
// over many seeds.
void run_tabletop(const TabletopRun& o) {
  namespace tt = sim::tabletop;
  tt::TabletopConfig config;
  config.image_width = o.width;
  config.image_height = o.height;
  config.wrist_camera = o.wrist;
  sim::TaskSpec task;
  task.target = o.family;
  task.action_interface = sim::ActionInterface::kJointPosition;
  if (o.evaluate > 0) {
    config.render = false;
    tt::TabletopEnv env(config);
    int successes = 0;
    long long steps = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < o.evaluate; ++i) {
      const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
      env.reset(seed, task);
      tt::TabletopExpert expert;
      expert.reset(env);
      sim::StepResult r;
      do r = tabletop_step(env, expert);
      while (!r.done);
      steps += env.steps();
      if (r.info.value("success", false)) {
        ++successes;
      } else if (!o.quiet) {
        std::cout << "seed " << seed << " (" << o.family << ") failed after " << env.steps()
                  << " steps: \"" << env.task().instruction << "\"\n";
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("expert (%s): %d/%d successes (%.1f%%), mean steps %.1f, %.1f s\n",
                o.family.c_str(), successes, o.evaluate, 100.0 * successes / o.evaluate,
                static_cast<double>(steps) / o.evaluate, seconds);
    return;
  }
  tt::TabletopEnv env(config);
  Observation obs = env.reset(o.seed, task);
  tt::TabletopExpert expert;
  expert.reset(env);
  std::cout << "seed " << o.seed << ", family " << o.family << ": \"" << env.task().instruction
            << "\"\n";
  for (const auto& s : env.active_steps()) {
    std::cout << "  step " << s.verb << (s.object.empty() ? "" : " " + s.object)
              << (s.target.empty() ? "" : " -> " + s.target) << "\n";
  }
  if (env.tabletop_task().requires_bell) {
    std::cout << (env.bell_episode() ? "  bell at " + std::to_string(env.bell_time_s()) + " s"
                                     : std::string("  no bell: the arm must stay still"))
              << "\n";
  }
  const bool save = !o.save_frames.empty();
  const fs::path dir = o.save_frames;
  if (save) fs::create_directories(dir);
  std::unique_ptr<sim::GifWriter> gif;
  auto save_frame = [&](int i, const Observation& frame) {
    if (!save) return;
    for (const auto& [name, image] : frame.images) {
      write_png(dir / numbered(name.c_str(), i), image);
    }
    const Image both = hstack(frame.images.at("overhead"), frame.images.at("front"));
    write_png(dir / numbered("frame", i), both);
    if (!gif) gif = std::make_unique<sim::GifWriter>(both.width, both.height, 10);
    gif->add_frame(both);
  };
  save_frame(0, obs);
  sim::StepResult r;
  int i = 0;
  do {
    r = tabletop_step(env, expert);
    ++i;
    if (!o.quiet && i % 10 == 0) {
      std::cout << "step " << i << ": t = " << r.info.value("time_s", 0.0) << " s, steps done "
                << r.info["steps_done"].dump() << "\n";
    }
    save_frame(i, r.observation);
  } while (!r.done);
  std::cout << (r.info.value("success", false) ? "success" : "failure") << " after " << i
            << " steps, " << r.info.value("time_s", 0.0) << " s simulated\n";
  if (save) {
    gif->write(dir / "episode.gif");
    const AudioClip track = env.episode_audio();
    if (!track.empty()) audio::write_wav((dir / "episode.wav").string(), track);
    std::cout << "wrote " << gif->frames() << " frames" << (track.empty() ? "" : " and episode.wav")
              << " to " << dir.string() << "\n";
  }
}

}  // namespace

void add_sim_command(CLI::App& app) {
  struct Options {
    std::string task = "nav";
    std::uint64_t seed = 0;
    std::string target;  // empty: by seed
    std::string interface = "json";
    std::string save_frames;
    int width = 128, height = 128;
    int evaluate = 0;
    bool quiet = false;
    std::string family = "pick_place";
    bool wrist = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("sim", "Run the scripted expert in a simulated world");
  cmd->add_option("--task", o->task, "world")
      ->check(CLI::IsMember({"nav", "tabletop"}))
      ->capture_default_str();
  cmd->add_option("--family", o->family,
                  "tabletop task family: pick_place, attribute, relational, two_step, context, "
                  "bell")
      ->check(CLI::IsMember(sim::tabletop::task_families()))
      ->capture_default_str();
  cmd->add_flag("--wrist", o->wrist, "tabletop: also render the wrist camera");
  cmd->add_option("--seed", o->seed, "episode seed")->capture_default_str();
  cmd->add_option("--target", o->target, "ball, medkit or trash_bin (default: by seed)")
      ->check(CLI::IsMember({"ball", "medkit", "trash_bin"}));
  cmd->add_option("--interface", o->interface, "action interface: json or twist")
      ->check(CLI::IsMember({"json", "twist"}))
      ->capture_default_str();
  cmd->add_option("--save-frames", o->save_frames,
                  "directory for camera frames, top-down maps, composites and episode.gif");
  cmd->add_option("--width", o->width, "camera width")->check(CLI::Range(8, 1024));
  cmd->add_option("--height", o->height, "camera height")->check(CLI::Range(8, 1024));
  cmd->add_option("--evaluate-expert", o->evaluate,
                  "run the expert on this many seeds (from --seed) without rendering and report "
                  "success rate and mean steps")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--quiet", o->quiet, "no per-step lines");
  cmd->callback([o] {
    if (o->task == "tabletop") {
      run_tabletop(TabletopRun{o->seed, o->family, o->save_frames, o->width, o->height, o->evaluate,
                               o->wrist, o->quiet});
      return;
    }
    const sim::ActionInterface interface = sim::parse_action_interface(o->interface);
    const char* targets[] = {"ball", "medkit", "trash_bin"};
    sim::nav::NavConfig config;
    config.image_width = o->width;
    config.image_height = o->height;

    if (o->evaluate > 0) {
      config.render = false;  // the expert reads geometry; images would only cost time
      NavEnv env(config);
      int successes = 0;
      long long steps_on_success = 0;
      const auto start = std::chrono::steady_clock::now();
      for (int i = 0; i < o->evaluate; ++i) {
        sim::TaskSpec task;
        task.target = o->target.empty() ? targets[i % 3] : o->target;
        task.action_interface = interface;
        env.reset(o->seed + static_cast<std::uint64_t>(i), task);
        sim::StepResult r;
        do r = expert_step(env);
        while (!r.done);
        if (r.info.value("success", false)) {
          ++successes;
          steps_on_success += env.steps();
        } else if (!o->quiet) {
          std::cout << "seed " << o->seed + i << " (" << task.target << ") failed after "
                    << env.steps() << " steps\n";
        }
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf("expert (%s): %d/%d successes (%.1f%%), mean steps to success %.2f, %.1f s\n",
                  o->interface.c_str(), successes, o->evaluate, 100.0 * successes / o->evaluate,
                  successes ? static_cast<double>(steps_on_success) / successes : 0.0, seconds);
      return;
    }

    NavEnv env(config);
    sim::TaskSpec task;
    task.target = o->target.empty() ? targets[o->seed % 3] : o->target;
    task.action_interface = interface;
    Observation obs = env.reset(o->seed, task);
    std::cout << "seed " << o->seed << ", room " << env.room().name << ", target " << task.target
              << ": \"" << env.task().instruction << "\"\n";
    const bool save = !o->save_frames.empty();
    const fs::path dir = o->save_frames;
    std::unique_ptr<sim::GifWriter> gif;
    auto save_frame = [&](int i, const Observation& frame) {
      if (!save) return;
      const Image map = sim::nav::draw_top_down_map(env);
      const Image& camera = frame.images.at("front");
      write_png(dir / numbered("front", i), camera);
      write_png(dir / numbered("map", i), map);
      const Image both = side_by_side(camera, map);
      write_png(dir / numbered("frame", i), both);
      write_png(dir / numbered("chase", i), env.render_camera(sim::nav::kChaseCamera, 320, 240));
      const Image small = resize(both, both.width / 2, both.height / 2);
      if (!gif) {
        const int delay = interface == sim::ActionInterface::kJsonCommand ? 60 : 10;
        gif = std::make_unique<sim::GifWriter>(small.width, small.height, delay);
      }
      gif->add_frame(small);
    };
    if (save) fs::create_directories(dir);
    save_frame(0, obs);
    sim::StepResult r;
    int i = 0;
    do {
      r = expert_step(env);
      ++i;
      if (!o->quiet) {
        std::cout << "step " << i << ": "
                  << (interface == sim::ActionInterface::kJsonCommand
                          ? r.info.value("command", std::string("?"))
                          : "twist")
                  << "  distance " << r.info.value("distance_m", 0.0)
                  << (r.info.value("collision", false) ? "  COLLISION" : "") << "\n";
      }
      save_frame(i, r.observation);
    } while (!r.done);
    std::cout << (r.info.value("success", false) ? "success" : "failure") << " after " << i
              << " steps, " << r.info.value("time_s", 0.0) << " s simulated\n";
    if (gif) {
      gif->write(dir / "episode.gif");
      std::cout << "wrote " << gif->frames() << " frames to " << dir.string() << "\n";
    }
  });
}

}  // namespace vla::app
