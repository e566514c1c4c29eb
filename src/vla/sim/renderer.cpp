#include "vla/sim/renderer.h"

#include <GL/osmesa.h>

#include <string>

#include "vla/core/error.h"

namespace vla::sim {

struct Renderer::Impl {
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> gl_buffer;  // OSMesa's default framebuffer (RGBA)
  mjvScene scene;
  mjvOption option;
  mjvCamera camera;
  mjrContext context;
  std::vector<unsigned char> rgb;  // read-back, bottom row first
  std::vector<float> depth;        // read-back z-buffer in [0, 1], bottom row first
};

namespace {

// Our context is current only while one of our calls runs, then released from the thread. A
// context left current on a thread after it returns would be a dangling pointer there once
// another thread destroys it (an env rebuilt on reset by the server's request thread while its
// frame thread had rendered: the next OSMesaMakeCurrent on the frame thread crashed, tabletop
// `POST /v1/episode` in vla serve).
class Current {
 public:
  Current(OSMesaContext gl, std::vector<unsigned char>& buffer, int width, int height) {
    if (!OSMesaMakeCurrent(gl, buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
      throw Error(ErrorCategory::kInternal, "OSMesaMakeCurrent failed");
    }
  }
  ~Current() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }
  Current(const Current&) = delete;
  Current& operator=(const Current&) = delete;
};

}  // namespace

Renderer::Renderer(std::shared_ptr<const Model> model, int width, int height)
    : model_(std::move(model)), width_(width), height_(height), impl_(std::make_unique<Impl>()) {
  const mjModel* m = model_->get();
  if (width <= 0 || height <= 0) {
    throw_invalid_argument("renderer size must be positive, got " + std::to_string(width) + "x" +
                           std::to_string(height));
  }
  if (width > m->vis.global.offwidth || height > m->vis.global.offheight) {
    throw_invalid_argument("renderer size " + std::to_string(width) + "x" + std::to_string(height) +
                           " exceeds the model's offscreen buffer " +
                           std::to_string(m->vis.global.offwidth) + "x" +
                           std::to_string(m->vis.global.offheight) +
                           "; raise <visual><global offwidth/offheight> in the MJCF");
  }
  impl_->gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (impl_->gl == nullptr) throw Error(ErrorCategory::kInternal, "OSMesaCreateContextExt failed");
  impl_->gl_buffer.resize(static_cast<std::size_t>(width) * height * 4);
  const Current current(impl_->gl, impl_->gl_buffer, width, height);

  mjv_defaultScene(&impl_->scene);
  mjv_defaultOption(&impl_->option);
  mjv_defaultCamera(&impl_->camera);
  mjr_defaultContext(&impl_->context);
  mjv_makeScene(m, &impl_->scene, 4000);
  mjr_makeContext(m, &impl_->context, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &impl_->context);
  if (impl_->context.currentBuffer != mjFB_OFFSCREEN) {
    throw Error(ErrorCategory::kInternal, "MuJoCo offscreen framebuffer is not available");
  }
  impl_->rgb.resize(static_cast<std::size_t>(width) * height * 3);
  impl_->depth.resize(static_cast<std::size_t>(width) * height);
}

Renderer::~Renderer() {
  {
    // The MuJoCo GL objects belong to our context: make it current before freeing them.
    const Current current(impl_->gl, impl_->gl_buffer, width_, height_);
    mjr_freeContext(&impl_->context);
    mjv_freeScene(&impl_->scene);
  }
  OSMesaDestroyContext(impl_->gl);
}

Image Renderer::render(mjData* data, std::string_view camera_name, DepthImage* depth) {
  return render(data, model_->camera_id(camera_name), depth);
}

Image Renderer::render(mjData* data, int camera_id, DepthImage* depth) {
  const mjModel* m = model_->get();
  if (camera_id < 0 || camera_id >= m->ncam) {
    throw_invalid_argument("camera id " + std::to_string(camera_id) + " out of range [0, " +
                           std::to_string(m->ncam) + ")");
  }
  const Current current(impl_->gl, impl_->gl_buffer, width_, height_);
  mjr_setBuffer(mjFB_OFFSCREEN, &impl_->context);
  impl_->camera.type = mjCAMERA_FIXED;
  impl_->camera.fixedcamid = camera_id;
  mjv_updateScene(m, data, &impl_->option, nullptr, &impl_->camera, mjCAT_ALL, &impl_->scene);
  const mjrRect viewport{0, 0, width_, height_};
  mjr_render(viewport, &impl_->scene, &impl_->context);
  mjr_readPixels(impl_->rgb.data(), depth != nullptr ? impl_->depth.data() : nullptr, viewport,
                 &impl_->context);

  // GL read-backs are bottom-up; images are top-down.
  Image image(width_, height_, 3);
  const std::size_t row_bytes = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) {
    const unsigned char* src = impl_->rgb.data() + (height_ - 1 - y) * row_bytes;
    std::copy(src, src + row_bytes, image.row(y));
  }
  if (depth != nullptr) {
    // Undo the perspective z-buffer mapping with the model's clip planes (scaled by extent).
    const double znear = m->vis.map.znear * m->stat.extent;
    const double zfar = m->vis.map.zfar * m->stat.extent;
    depth->width = width_;
    depth->height = height_;
    depth->metres.resize(impl_->depth.size());
    for (int y = 0; y < height_; ++y) {
      const float* src = impl_->depth.data() + static_cast<std::size_t>(height_ - 1 - y) * width_;
      float* dst = depth->metres.data() + static_cast<std::size_t>(y) * width_;
      for (int x = 0; x < width_; ++x) {
        dst[x] = static_cast<float>(znear / (1.0 - src[x] * (1.0 - znear / zfar)));
      }
    }
  }
  return image;
}

}  // namespace vla::sim
