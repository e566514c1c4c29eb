#include "vla/sim/worlds/nav/top_down_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace vla::sim::nav {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

class Canvas {
 public:
  Canvas(const Rect& world, double ppm)
      : world_(world),
        ppm_(ppm),
        image_(static_cast<int>(std::ceil(2 * world.hx * ppm)),
               static_cast<int>(std::ceil(2 * world.hy * ppm)), 3) {}

  // World (x right, y up) to pixel (x right, y down).
  double px(double x) const { return (x - world_.x0()) * ppm_; }
  double py(double y) const { return (world_.y1() - y) * ppm_; }

  void pixel(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    for (int k = 0; k < 3; ++k) image_.at(x, y, k) = c[k];
  }
  void fill(const Rgb& c) {
    for (int y = 0; y < image_.height; ++y) {
      for (int x = 0; x < image_.width; ++x) pixel(x, y, c);
    }
  }
  void rect(double x0, double y0, double x1, double y1, const Rgb& c) {
    for (int y = static_cast<int>(py(y1)); y <= static_cast<int>(py(y0)); ++y) {
      for (int x = static_cast<int>(px(x0)); x <= static_cast<int>(px(x1)); ++x) pixel(x, y, c);
    }
  }
  void circle(double cx, double cy, double r, const Rgb& c, double ring = 0.0) {
    const double pr = r * ppm_, inner = ring > 0 ? (r - ring) * ppm_ : -1.0;
    for (int y = static_cast<int>(py(cy) - pr - 1); y <= static_cast<int>(py(cy) + pr + 1); ++y) {
      for (int x = static_cast<int>(px(cx) - pr - 1); x <= static_cast<int>(px(cx) + pr + 1); ++x) {
        const double d = std::hypot(x + 0.5 - px(cx), y + 0.5 - py(cy));
        if (d <= pr && d >= inner) pixel(x, y, c);
      }
    }
  }
  void line(double x0, double y0, double x1, double y1, const Rgb& c, double width_px = 2.0) {
    const double ax = px(x0), ay = py(y0), bx = px(x1), by = py(y1);
    const int steps = static_cast<int>(std::max(std::abs(bx - ax), std::abs(by - ay))) + 1;
    const int half = static_cast<int>(width_px / 2);
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      const int x = static_cast<int>(ax + t * (bx - ax)), y = static_cast<int>(ay + t * (by - ay));
      for (int dy = -half; dy <= half; ++dy) {
        for (int dx = -half; dx <= half; ++dx) pixel(x + dx, y + dy, c);
      }
    }
  }
  Image take() { return std::move(image_); }

 private:
  Rect world_;
  double ppm_;
  Image image_;
};

}  // namespace

Image draw_top_down_map(const NavEnv& env, double ppm) {
  const Layout& layout = ward_layout();
  const Rect world{0, 0, layout.outer.hx + 0.3, layout.outer.hy + 0.3};
  Canvas canvas(world, ppm);
  canvas.fill({200, 200, 200});
  const Rect& o = layout.outer;
  canvas.rect(o.x0(), o.y0(), o.x1(), o.y1(), {236, 236, 232});
  const Rect& room = env.room().bounds;
  canvas.rect(room.x0(), room.y0(), room.x1(), room.y1(), {250, 248, 235});  // this episode's room
  for (const Rect& w : layout.walls) canvas.rect(w.x0(), w.y0(), w.x1(), w.y1(), {70, 75, 80});

  const std::string& goal = env.task().target;
  for (const PlacedObject& p : env.objects()) {
    if (!p.present) continue;
    if (p.name == "ball") {
      canvas.circle(p.x, p.y, p.half_x + 0.04, {20, 20, 20});
      canvas.circle(p.x, p.y, p.half_x, {255, 255, 255});
    } else if (p.name == "trash_bin") {
      canvas.circle(p.x, p.y, p.half_x, {60, 110, 90});
    } else if (p.name == "medkit") {
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      const double ex = std::abs(c) * p.half_x + std::abs(s) * p.half_y;
      const double ey = std::abs(s) * p.half_x + std::abs(c) * p.half_y;
      canvas.rect(p.x - ex, p.y - ey, p.x + ex, p.y + ey, {250, 250, 250});
      canvas.line(p.x - 0.08, p.y, p.x + 0.08, p.y, {210, 20, 20}, 3);
      canvas.line(p.x, p.y - 0.08, p.x, p.y + 0.08, {210, 20, 20}, 3);
    } else {  // furniture: footprint is axis-aligned by construction
      const bool bed = p.name.rfind("bed", 0) == 0;
      const bool chair = p.name.rfind("chair", 0) == 0;
      const Rgb colour = bed ? Rgb{110, 150, 205} : chair ? Rgb{60, 90, 150} : Rgb{165, 125, 85};
      canvas.rect(p.x - p.half_x, p.y - p.half_y, p.x + p.half_x, p.y + p.half_y, colour);
    }
    if (p.name == goal)
      canvas.circle(p.x, p.y, std::hypot(p.half_x, p.half_y) + 0.18, {230, 40, 40}, 0.06);
  }

  const auto& path = env.path();
  for (std::size_t i = 1; i < path.size(); ++i) {
    canvas.line(path[i - 1].x, path[i - 1].y, path[i].x, path[i].y, {40, 110, 230}, 2);
  }
  const Pose2 pose = env.robot_pose();
  // The camera's horizontal field of view as two rays, so the map explains what the camera sees.
  const double half_fov = std::atan(std::tan(env.config().fovy_deg * std::numbers::pi / 360.0) *
                                    env.config().image_width / env.config().image_height);
  for (double side : {-1.0, 1.0}) {
    const double a = pose.yaw + side * half_fov;
    canvas.line(pose.x, pose.y, pose.x + 1.5 * std::cos(a), pose.y + 1.5 * std::sin(a),
                {240, 170, 40}, 1);
  }
  canvas.circle(pose.x, pose.y, 0.2, {235, 140, 25});
  canvas.line(pose.x, pose.y, pose.x + 0.3 * std::cos(pose.yaw), pose.y + 0.3 * std::sin(pose.yaw),
              {30, 30, 30}, 3);
  return canvas.take();
}

}  // namespace vla::sim::nav
