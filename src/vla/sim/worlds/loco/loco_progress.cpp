#include "vla/sim/worlds/loco/loco_progress.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vla::sim::loco {
namespace {

constexpr double kAtRest = 0.05;  // m/s

double deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

double speed(const mjData* d, int qvel) {
  return std::sqrt(d->qvel[qvel] * d->qvel[qvel] + d->qvel[qvel + 1] * d->qvel[qvel + 1] +
                   d->qvel[qvel + 2] * d->qvel[qvel + 2]);
}

double body_yaw(const mjData* d, int body) {
  const mjtNum* q = d->xquat + 4 * body;
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

// (x, y) of `p` in the frame of a prop at (ox, oy) turned by yaw.
std::array<double, 2> local(double px, double py, double ox, double oy, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * (px - ox) + s * (py - oy), -s * (px - ox) + c * (py - oy)};
}

// Distance from point p to the segment a-b (3-D).
double segment_distance(const mjtNum* p, const mjtNum* a, const mjtNum* b) {
  double ab[3], ap[3], t = 0.0, n = 0.0;
  for (int k = 0; k < 3; ++k) {
    ab[k] = b[k] - a[k];
    ap[k] = p[k] - a[k];
    t += ab[k] * ap[k];
    n += ab[k] * ab[k];
  }
  t = n > 0 ? std::clamp(t / n, 0.0, 1.0) : 0.0;
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) d2 += (ap[k] - t * ab[k]) * (ap[k] - t * ab[k]);
  return std::sqrt(d2);
}

int qvel_of(const mjModel* m, int body) {
  return body < 0 ? -1 : m->jnt_dofadr[m->body_jntadr[body]];
}

}  // namespace

TaskProgress::TaskProgress(const mjModel* m, const LocoScene& scene) : model_(m), scene_(scene) {
  auto names = [&](std::initializer_list<const char*> n) {
    for (const char* s : n) subgoals_.push_back({s, false, 0.0});
  };
  switch (scene.task) {
    case LocoTask::kBagPacking:
      names({"grasp", "sidestep", "squat", "place"});
      item_body_ = mj_name2id(m, mjOBJ_BODY, "bag");
      break;
    case LocoTask::kBoxLoading:
      names({"squat", "grasp", "rise", "turn", "place"});
      item_body_ = mj_name2id(m, mjOBJ_BODY, "box");
      cart_body_ = mj_name2id(m, mjOBJ_BODY, "cart");
      break;
    case LocoTask::kCartPushing:
      names({"grab", "push", "heading", "stop"});
      cart_body_ = mj_name2id(m, mjOBJ_BODY, "cart");
      break;
  }
  item_qvel_ = qvel_of(m, item_body_);
  cart_qvel_ = qvel_of(m, cart_body_);
  handle_geom_ = mj_name2id(m, mjOBJ_GEOM, "cart_handle");
  left_grip_ = mj_name2id(m, mjOBJ_SITE, "l_grip");
  right_grip_ = mj_name2id(m, mjOBJ_SITE, "r_grip");
}

void TaskProgress::mark(std::size_t i, bool done, double value) {
  subgoals_[i].done = subgoals_[i].done || done;
  subgoals_[i].value = value;
}

void TaskProgress::update(const mjData* d, const LocoBody& body) {
  const BaseState b = body.base(d);
  if (!started_) {
    start_x_ = b.x;
    start_y_ = b.y;
    start_yaw_ = b.yaw;
    started_ = true;
  }
  switch (scene_.task) {
    case LocoTask::kBagPacking:
      bag(d, b);
      break;
    case LocoTask::kBoxLoading:
      box(d, b);
      break;
    case LocoTask::kCartPushing:
      cart(d, body);
      break;
  }
}

void TaskProgress::bag(const mjData* d, const BaseState& b) {
  const Prop& bag = scene_.prop("bag");
  const mjtNum* p = d->xpos + 3 * item_body_;
  const double lift = p[2] - bag.half[2] - kShelfTopM;
  mark(0, lift >= 0.04, lift);
  if (subgoals_[0].done) {
    const auto moved = local(b.x, b.y, start_x_, start_y_, start_yaw_);
    const double fraction = moved[1] / scene_.sidestep_m;
    mark(1, fraction >= 0.8, moved[1]);
    mark(2, b.z <= 0.30, b.z);
  }
  const Prop& c = scene_.prop("container");
  const auto in = local(p[0], p[1], c.x, c.y, c.yaw);
  const bool inside = std::abs(in[0]) < c.half[0] && std::abs(in[1]) < c.half[1] &&
                      p[2] - bag.half[2] < 2 * c.half[2];
  subgoals_[3].done = inside && speed(d, item_qvel_) < kAtRest;
  subgoals_[3].value = std::hypot(in[0], in[1]);
}

void TaskProgress::box(const mjData* d, const BaseState& b) {
  const Prop& box = scene_.prop("box");
  const mjtNum* p = d->xpos + 3 * item_body_;
  const double lift = p[2] - box.half[2];
  const bool holding = lift >= 0.05;
  if (!subgoals_[1].done) mark(0, b.z <= 0.29, b.z);
  mark(1, holding, lift);
  if (subgoals_[1].done && holding) {
    mark(2, b.z >= 0.33, b.z);
    const double turned = std::abs(deg(wrap_angle(b.yaw - start_yaw_)));
    mark(3, turned >= 60.0, turned);
  }
  const mjtNum* cp = d->xpos + 3 * cart_body_;
  const auto on = local(p[0], p[1], cp[0], cp[1], body_yaw(d, cart_body_));
  const Prop& cart = scene_.prop("cart");
  const double above = p[2] - box.half[2] - (cp[2] + kCartDeckTopM);
  const bool placed = std::abs(on[0]) < cart.half[0] && std::abs(on[1]) < cart.half[1] &&
                      above > -0.01 && above < 0.03 && speed(d, item_qvel_) < kAtRest;
  subgoals_[4].done = placed;
  subgoals_[4].value = above;
}

void TaskProgress::cart(const mjData* d, const LocoBody& body) {
  const mjtNum* cp = d->xpos + 3 * cart_body_;
  if (handle_geom_ >= 0) {
    // The handle bar's ends from its geom frame (a capsule along its local z).
    const mjtNum* c = d->geom_xpos + 3 * handle_geom_;
    const mjtNum* r = d->geom_xmat + 9 * handle_geom_;
    const double half = model_->geom_size[3 * handle_geom_ + 1];
    const mjtNum a[3] = {c[0] - half * r[2], c[1] - half * r[5], c[2] - half * r[8]};
    const mjtNum e[3] = {c[0] + half * r[2], c[1] + half * r[5], c[2] + half * r[8]};
    const double dl = segment_distance(d->site_xpos + 3 * left_grip_, a, e);
    const double dr = segment_distance(d->site_xpos + 3 * right_grip_, a, e);
    const auto g = body.grippers(d);
    mark(0, dl <= 0.08 && dr <= 0.08 && g[0] < 0.5 && g[1] < 0.5, std::max(dl, dr));
  }
  const Prop& start = scene_.prop("cart");
  const double along = (cp[0] - start.x) * std::cos(scene_.push_heading) +
                       (cp[1] - start.y) * std::sin(scene_.push_heading);
  mark(1, along >= 1.0, along);
  const double off = std::abs(deg(wrap_angle(body_yaw(d, cart_body_) - scene_.push_heading)));
  subgoals_[2].done = subgoals_[1].done && off <= 10.0;
  subgoals_[2].value = off;
  const double to_mark = std::hypot(cp[0] - scene_.mark_x, cp[1] - scene_.mark_y);
  subgoals_[3].done = to_mark <= 0.15 && speed(d, cart_qvel_) < kAtRest;
  subgoals_[3].value = to_mark;
}

double TaskProgress::score() const {
  const auto done =
      std::count_if(subgoals_.begin(), subgoals_.end(), [](const Subgoal& s) { return s.done; });
  return subgoals_.empty() ? 0.0 : static_cast<double>(done) / subgoals_.size();
}

bool TaskProgress::success() const {
  return std::all_of(subgoals_.begin(), subgoals_.end(), [](const Subgoal& s) { return s.done; });
}

}  // namespace vla::sim::loco
