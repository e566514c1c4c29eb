// `vla render`: renders one frame of an MJCF scene offscreen (no display) and writes a PNG.
// Proves the MuJoCo + OSMesa toolchain; with no --mjcf it renders the built-in smoke scene.
#include <filesystem>
#include <iostream>
#include <string>

#include "commands.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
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
  cmd->callback([options] {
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
