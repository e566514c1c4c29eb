// `vla render`: renders one frame of an MJCF scene offscreen (no display) and writes a PNG.
// Proves the MuJoCo + OSMesa toolchain; with no --mjcf it renders the built-in smoke scene, and
// with --task a world's episode as it starts (any of its cameras or views, e.g. for docs).
#include <filesystem>
#include <iostream>
#include <string>

#include "commands.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/sim/registry.h"
#include "vla/sim/renderer.h"
#include "vla/sim/smoke_scene.h"

namespace vla::app {

void add_render_command(CLI::App& app) {
  struct Options {
    std::string out = "out/smoke.png";
    int width = 320;
    int height = 240;
    std::string mjcf;
    std::string camera;
    std::string task, target, interface;
    std::uint64_t seed = 1;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("render", "Render one offscreen frame of a MuJoCo scene");
  cmd->add_option("--out", options->out, "PNG file to write")->capture_default_str();
  cmd->add_option("--width", options->width, "image width in pixels")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--height", options->height, "image height in pixels")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--mjcf", options->mjcf, "MJCF file (default: a built-in scene)");
  cmd->add_option("--camera", options->camera,
                  "camera name (default: 'main' for the built-in scene, else the first camera)");
  cmd->add_option("--task", options->task,
                  "render this world's episode after reset instead of an MJCF scene")
      ->check(CLI::IsMember(sim::world_names()));
  cmd->add_option("--target", options->target, "--task: the episode's target (default: the first)");
  cmd->add_option("--interface", options->interface,
                  "--task: the action interface to reset with (default: the world's first)");
  cmd->add_option("--seed", options->seed, "--task: episode seed")->capture_default_str();
  cmd->callback([options] {
    if (!options->task.empty()) {
      const sim::World& world = sim::find_world(options->task);
      sim::EnvOptions env_options;
      env_options.render = false;
      const auto env = world.make_env(env_options);
      sim::TaskSpec task;
      task.target = options->target.empty() ? world.default_target() : options->target;
      world.check_target(task.target);
      task.action_interface = options->interface.empty()
                                  ? world.features().actions.front().interface
                                  : sim::parse_action_interface(options->interface);
      env->reset(options->seed, task);
      const std::string camera =
          options->camera.empty() ? world.features().cameras.front().name : options->camera;
      const Image frame = env->render_camera(camera, options->width, options->height);
      write_png(options->out, frame);
      std::cout << "wrote " << options->out << " (" << world.name() << " " << task.target << ", "
                << camera << ", " << frame.width << "x" << frame.height << ")\n";
      return;
    }
    std::string xml;
    std::string source = "<built-in smoke scene>";
    if (options->mjcf.empty()) {
      xml = sim::smoke_scene_xml(options->width, options->height);
    } else {
      xml = read_file(options->mjcf);
      source = options->mjcf;
    }
    auto model = sim::Model::from_xml(xml, source);
    sim::Data data(model);
    mj_forward(model->get(), data.get());
    sim::Renderer renderer(model, options->width, options->height);
    int camera = 0;
    if (!options->camera.empty()) {
      camera = model->camera_id(options->camera);
    } else if (options->mjcf.empty()) {
      camera = model->camera_id(sim::kSmokeCamera);
    }
    const Image frame = renderer.render(data.get(), camera);
    write_png(options->out, frame);
    std::cout << "wrote " << options->out << " (" << frame.width << "x" << frame.height << ")\n";
  });
}

}  // namespace vla::app
