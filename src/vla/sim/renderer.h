// Renderer: offscreen rendering of a Model's named cameras through OSMesa (software GL, no
// display needed).
//
// Each Renderer owns its own GL context, scene and MuJoCo render context, and makes its context
// current at the start of every call, so several renderers (one per env) can live in one
// process. A Renderer is not thread-safe: use one per thread.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "vla/core/image.h"
#include "vla/sim/model.h"

namespace vla::sim {

// Depth in metres along the camera's viewing axis (not the ray length), row-major, top row first.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> metres;
  float at(int x, int y) const { return metres[static_cast<std::size_t>(y) * width + x]; }
};

class Renderer {
 public:
  // `width` x `height` must not exceed the model's <visual><global offwidth/offheight>.
  Renderer(std::shared_ptr<const Model> model, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  // RGB (3 channels, top row first) from the fixed camera `camera_id` for state `data`; fills
  // `depth` too when it is not null. mjv_updateScene needs a mutable mjData, hence non-const.
  Image render(mjData* data, int camera_id, DepthImage* depth = nullptr);
  Image render(mjData* data, std::string_view camera_name, DepthImage* depth = nullptr);

 private:
  struct Impl;
  std::shared_ptr<const Model> model_;
  int width_;
  int height_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vla::sim
