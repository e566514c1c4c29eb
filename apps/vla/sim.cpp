// `vla sim`: run a world's scripted expert and look at it — per-step log, saved camera frames,
// a composite with the world's map, a GIF and the sound track as WAV; or measure the expert
// over many seeds. Works for every registered world through sim::World alone.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "vla/audio/wav.h"
#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/sim/gif_writer.h"
#include "vla/sim/registry.h"

namespace vla::app {
namespace {

namespace fs = std::filesystem;

struct SimRun {
  std::string task = "nav";
  std::uint64_t seed = 0;
  std::string target;     // empty: by seed (one episode) or cycling (evaluation)
  std::string interface;  // empty: json where the world takes text commands, else its first
  std::string save_frames;
  int width = 0, height = 0;  // 0: the world's default
  std::vector<std::string> extra_cameras;
  int evaluate = 0;
  bool quiet = false;
};

std::string frame_file(const std::string& prefix, int i) {
  char n[16];
  std::snprintf(n, sizeof n, "_%04d.png", i);
  return prefix + n;
}

// Colour images left to right, each scaled to the tallest one's height.
Image hstack(const std::vector<const Image*>& parts) {
  int height = 0;
  for (const Image* p : parts) height = std::max(height, p->height);
  std::vector<Image> scaled;
  int width = 0;
  for (const Image* p : parts) {
    scaled.push_back(resize(*p, p->width * height / p->height, height));
    width += scaled.back().width;
  }
  Image out(width, height, 3);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = out.row(y);
    for (const Image& s : scaled) row = std::copy(s.row(y), s.row(y) + s.width * 3, row);
  }
  return out;
}

sim::ActionInterface choose_interface(const sim::World& world, const std::string& name) {
  if (!name.empty()) {
    const sim::ActionInterface interface = sim::parse_action_interface(name);
    world.features().action(interface);  // throws, listing the world's interfaces
    return interface;
  }
  if (world.features().takes(sim::ActionInterface::kJsonCommand)) {
    return sim::ActionInterface::kJsonCommand;
  }
  return world.features().actions.front().interface;
}

std::unique_ptr<sim::Env> make_env(const sim::World& world, const SimRun& o, bool render) {
  sim::EnvOptions options;
  options.image_width = o.width;
  options.image_height = o.height;
  options.render = render;
  options.extra_cameras = o.extra_cameras;
  return world.make_env(options);
}

// Runs one expert episode to its end; `on_step` sees each step.
template <typename OnStep>
sim::StepResult run_episode(const sim::World& world, sim::Env& env, sim::ActionInterface interface,
                            OnStep on_step) {
  const std::unique_ptr<sim::Expert> expert = world.make_expert(interface);
  sim::StepResult r;
  do {
    const sim::Action action = expert->next(env);
    r = env.step(action);
    on_step(action, r);
  } while (!r.done);
  return r;
}

// `--evaluate-expert N`: the expert on N seeds without rendering.
void evaluate_expert(const sim::World& world, const SimRun& o, sim::ActionInterface interface) {
  const auto targets = world.targets();
  const std::unique_ptr<sim::Env> env = make_env(world, o, false);
  int successes = 0;
  long long steps_on_success = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < o.evaluate; ++i) {
    sim::TaskSpec task;
    task.target =
        o.target.empty() ? targets[static_cast<std::size_t>(i) % targets.size()] : o.target;
    task.action_interface = interface;
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
    env->reset(seed, task);
    const sim::StepResult r = run_episode(world, *env, interface, [](auto&, auto&) {});
    if (r.success) {
      ++successes;
      steps_on_success += env->steps();
    } else if (!o.quiet) {
      std::cout << "seed " << seed << " (" << task.target << ") failed after " << env->steps()
                << " steps: \"" << env->task().instruction << "\"\n";
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("expert (%s, %s): %d/%d successes (%.1f%%), mean steps to success %.2f, %.1f s\n",
              world.name().c_str(), sim::to_string(interface).c_str(), successes, o.evaluate,
              100.0 * successes / o.evaluate,
              successes ? static_cast<double>(steps_on_success) / successes : 0.0, seconds);
}

// Writes every camera of each frame, the world's extra views and a composite (colour cameras
// and the world's map side by side), and collects the composites into episode.gif.
class FrameSaver {
 public:
  FrameSaver(const sim::World& world, sim::Env& env, fs::path dir, bool text_commands)
      : world_(world), env_(env), dir_(std::move(dir)), delay_cs_(text_commands ? 60 : 10) {
    fs::create_directories(dir_);
  }

  void save(int i, const Observation& frame) {
    std::vector<const Image*> colour;
    for (const auto& camera : world_.features().cameras) {
      const auto it = frame.images.find(camera.name);
      if (it == frame.images.end()) continue;
      write_png(dir_ / frame_file(camera.name, i), it->second);
      if (it->second.channels == 3) colour.push_back(&it->second);
    }
    const Image map = world_.map_image(env_, 30.0);
    if (!map.empty()) {
      write_png(dir_ / frame_file("map", i), map);
      colour.push_back(&map);
    }
    for (const auto& view : world_.views()) {
      write_png(dir_ / frame_file(view.name, i),
                env_.render_camera(view.name, view.width, view.height));
    }
    if (colour.empty()) return;
    const Image both = hstack(colour);
    write_png(dir_ / frame_file("frame", i), both);
    // Wide composites are halved so the GIF stays a size a browser or a chat shows whole.
    const Image small = both.width > 512 ? resize(both, both.width / 2, both.height / 2) : both;
    if (!gif_) gif_ = std::make_unique<sim::GifWriter>(small.width, small.height, delay_cs_);
    gif_->add_frame(small);
  }

  void finish() {
    std::string wrote;
    if (gif_) {
      gif_->write(dir_ / "episode.gif");
      wrote = std::to_string(gif_->frames()) + " frames";
    }
    const AudioClip track = world_.episode_audio(env_);
    if (!track.empty()) {
      audio::write_wav((dir_ / "episode.wav").string(), track);
      wrote += wrote.empty() ? "episode.wav" : " and episode.wav";
    }
    if (!wrote.empty()) std::cout << "wrote " << wrote << " to " << dir_.string() << "\n";
  }

 private:
  const sim::World& world_;
  sim::Env& env_;
  fs::path dir_;
  int delay_cs_;
  std::unique_ptr<sim::GifWriter> gif_;
};

// One episode with its log and, with --save-frames, its pictures and sound.
void show_episode(const sim::World& world, const SimRun& o, sim::ActionInterface interface) {
  const auto targets = world.targets();
  const std::unique_ptr<sim::Env> env = make_env(world, o, true);
  sim::TaskSpec task;
  task.target = o.target.empty() ? targets[o.seed % targets.size()] : o.target;
  task.action_interface = interface;
  const Observation first = env->reset(o.seed, task);
  std::cout << "seed " << o.seed << ", " << world.name() << ", target " << task.target << ": \""
            << env->task().instruction << "\"\n";
  for (const auto& line : world.describe_episode(*env)) std::cout << "  " << line << "\n";
  std::unique_ptr<FrameSaver> saver;
  if (!o.save_frames.empty()) {
    saver = std::make_unique<FrameSaver>(world, *env, o.save_frames,
                                         interface == sim::ActionInterface::kJsonCommand);
    saver->save(0, first);
  }
  int i = 0;
  const sim::StepResult r =
      run_episode(world, *env, interface, [&](const sim::Action& a, const sim::StepResult& s) {
        ++i;
        if (!o.quiet) {
          std::printf("step %d: t = %.2f s%s%s  %s\n", i, s.time_s, s.rejected ? "  REJECTED " : "",
                      s.rejected ? s.reason.c_str() : "", world.describe_step(*env, a, s).c_str());
        }
        if (saver) saver->save(i, s.observation);
      });
  std::printf("%s after %d steps, %.2f s simulated\n", r.success ? "success" : "failure", i,
              r.time_s);
  if (saver) saver->finish();
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimRun>();
  CLI::App* cmd = app.add_subcommand("sim", "Run a world's scripted expert and look at it");
  std::string worlds;
  for (const auto& w : sim::world_names()) worlds += (worlds.empty() ? "" : ", ") + w;
  cmd->add_option("--task", o->task, "world: " + worlds)->capture_default_str();
  cmd->add_option("--target,--family", o->target,
                  "the world's target or task family (nav: ball, medkit, trash_bin; tabletop: "
                  "pick_place, attribute, relational, two_step, context, bell); default: by seed");
  cmd->add_option("--interface", o->interface,
                  "action interface (json, twist, joint_position, joint_delta, ee_delta); "
                  "default: json where the world takes it, else the world's first");
  cmd->add_option("--seed", o->seed, "episode seed")->capture_default_str();
  cmd->add_option("--save-frames", o->save_frames,
                  "directory for camera frames, the world's map and views, composites, "
                  "episode.gif and (worlds with sound) episode.wav");
  cmd->add_option("--width", o->width, "camera width (default: the world's)")
      ->check(CLI::Range(8, 1024));
  cmd->add_option("--height", o->height, "camera height (default: the world's)")
      ->check(CLI::Range(8, 1024));
  cmd->add_option("--camera", o->extra_cameras,
                  "also render this optional camera (tabletop: wrist; nav: front_depth)");
  cmd->add_option("--evaluate-expert", o->evaluate,
                  "run the expert on this many seeds (from --seed) without rendering and report "
                  "success rate and mean steps; targets cycle unless --target names one")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--quiet", o->quiet, "no per-step or per-failure lines");
  cmd->callback([o] {
    const sim::World& world = sim::find_world(o->task);
    if (!o->target.empty()) world.check_target(o->target);
    world.check_optional_cameras(o->extra_cameras);
    const sim::ActionInterface interface = choose_interface(world, o->interface);
    if (o->evaluate > 0) {
      evaluate_expert(world, *o, interface);
    } else {
      show_episode(world, *o, interface);
    }
  });
}

}  // namespace vla::app
