#include "vla/sim/worlds/loco/loco_gait_schedule.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

namespace vla::sim::loco {
namespace {

// Structured upper-body motions replayed in phase 2, as keyframes (s; waist yaw, waist pitch,
// left shoulder pitch, roll, elbow, right shoulder pitch, roll, elbow): what loco-manipulation
// does with the arms — reach ahead, lift a load to the chest, turn the waist with the arms out,
// lean to the floor, swing one arm. Each loops.
struct Keyframe {
  double t;
  std::array<double, kUpperJoints> q;
};
const std::vector<std::vector<Keyframe>>& clips() {
  static const std::vector<std::vector<Keyframe>> c = {
      {{0.0, {0, 0, 0, 0.15, -0.3, 0, -0.15, -0.3}},
       {1.2, {0, 0.2, -1.5, 0.1, -0.2, -1.5, -0.1, -0.2}},
       {2.4, {0, 0, 0, 0.15, -0.3, 0, -0.15, -0.3}}},
      {{0.0, {0, 0.4, -1.0, 0.2, -1.2, -1.0, -0.2, -1.2}},
       {1.5, {0, -0.2, -2.2, 0.1, -1.8, -2.2, -0.1, -1.8}},
       {3.0, {0, 0.4, -1.0, 0.2, -1.2, -1.0, -0.2, -1.2}}},
      {{0.0, {-1.2, 0, -0.8, 1.0, -0.5, -0.8, -1.0, -0.5}},
       {1.6, {1.2, 0, -0.8, 1.0, -0.5, -0.8, -1.0, -0.5}},
       {3.2, {-1.2, 0, -0.8, 1.0, -0.5, -0.8, -1.0, -0.5}}},
      {{0.0, {0, 0, 0, 0.15, -0.3, 0, -0.15, -0.3}},
       {1.5, {0, 0.9, -0.9, 0.2, -0.6, -0.9, -0.2, -0.6}},
       {3.0, {0, 0, 0, 0.15, -0.3, 0, -0.15, -0.3}}},
      {{0.0, {0.3, 0, 0.8, 0.3, -0.5, 0, -0.15, -0.3}},
       {0.8, {0.3, 0, -2.0, 0.3, -0.5, 0, -0.15, -0.3}},
       {1.6, {0.3, 0, 0.8, 0.3, -0.5, 0, -0.15, -0.3}}},
  };
  return c;
}

std::array<double, kUpperJoints> clip_pose(const std::vector<Keyframe>& clip, double t) {
  t = std::fmod(t, clip.back().t);
  for (std::size_t k = 1; k < clip.size(); ++k) {
    if (t <= clip[k].t) {
      const double a = (t - clip[k - 1].t) / (clip[k].t - clip[k - 1].t);
      std::array<double, kUpperJoints> q{};
      for (int i = 0; i < kUpperJoints; ++i) {
        q[i] = clip[k - 1].q[i] + a * (clip[k].q[i] - clip[k - 1].q[i]);
      }
      return q;
    }
  }
  return clip.back().q;
}

// The test protocol's segments: flags (forward, lateral, yaw) and seconds; 22 s in all.
struct ProtocolSegment {
  int forward, lateral, yaw;
  double seconds;
};
constexpr ProtocolSegment kProtocol[] = {
    {1, 0, 0, 3.0}, {0, 0, 0, 2.0}, {0, 1, 0, 2.5}, {0, 0, 0, 2.0},  {-1, 0, 0, 2.0},
    {0, 0, 0, 2.0}, {0, 0, 1, 2.0}, {0, 0, 0, 2.0}, {0, -1, 0, 2.5}, {0, 0, 0, 2.0}};

int draw_flag(Rng& rng, double p_zero) {
  if (rng.bernoulli(p_zero)) return 0;
  return rng.bernoulli(0.5) ? 1 : -1;
}

}  // namespace

VelocityCommand cruise_velocity(const LocoCommand& c) {
  return {c.forward * kCruiseForward, c.lateral * kCruiseLateral, c.yaw * kCruiseYaw, c.stance_m};
}

GaitSchedule::GaitSchedule(const ScheduleOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {
  upper_ = default_upper_pose();
  upper_goal_ = upper_;
  clip_ = static_cast<int>(rng_.uniform_int(0, static_cast<int>(clips().size()) - 1));
  clip_t_ = rng_.uniform(0.0, clips()[clip_].back().t);
  next_segment();
  next_pose();
}

void GaitSchedule::next_segment() {
  if (options_.protocol) {
    const ProtocolSegment& p = kProtocol[protocol_segment_++ % std::size(kProtocol)];
    segment_left_ = static_cast<int>(std::lround(p.seconds * options_.control_hz));
    flags_ = LocoCommand{p.forward, p.lateral, p.yaw, kStandHeightM};
    velocity_ = cruise_velocity(flags_);
    return;
  }
  segment_left_ = static_cast<int>(rng_.uniform(1.5, 3.0) * options_.control_hz);
  LocoCommand f;
  if (!rng_.bernoulli(0.3)) {  // else: stand still
    f.forward = draw_flag(rng_, 0.4);
    f.lateral = draw_flag(rng_, 0.7);
    f.yaw = draw_flag(rng_, 0.65);
  }
  f.stance_m = rng_.bernoulli(0.6) ? kStandHeightM : rng_.uniform(kMinStanceM + 0.02, kMaxStanceM);
  flags_ = f;
  velocity_ = cruise_velocity(f);
  if (!options_.discrete) {  // the baseline: any velocity within the cruise box
    velocity_.forward = f.forward == 0 ? 0.0 : rng_.uniform(-kCruiseForward, kCruiseForward);
    velocity_.lateral = f.lateral == 0 ? 0.0 : rng_.uniform(-kCruiseLateral, kCruiseLateral);
    velocity_.yaw_rate = f.yaw == 0 ? 0.0 : rng_.uniform(-kCruiseYaw, kCruiseYaw);
  } else if (options_.phase == 1) {  // basic gait: the speeds vary around cruise
    const double s = rng_.uniform(0.6, 1.4);
    velocity_.forward *= s;
    velocity_.lateral *= s;
    velocity_.yaw_rate *= s;
  }
}

void GaitSchedule::next_pose() {
  pose_left_ = static_cast<int>(rng_.uniform(1.0, 2.5) * options_.control_hz);
  const auto& r = upper_joint_ranges();
  const auto& rest = default_upper_pose();
  for (int i = 0; i < kUpperJoints; ++i) {
    // Within 60% of the way from rest to each limit.
    upper_goal_[i] = rest[i] + 0.6 * rng_.uniform(r[i][0] - rest[i], r[i][1] - rest[i]);
  }
}

void GaitSchedule::step_upper() {
  const double dt = 1.0 / options_.control_hz;
  if (options_.protocol && !options_.disturb) {
    upper_ = default_upper_pose();
    return;
  }
  if (options_.phase >= 2 || options_.protocol) {
    clip_t_ += dt;
    upper_ = clip_pose(clips()[clip_], clip_t_);
    return;
  }
  if (--pose_left_ <= 0) next_pose();
  const double max_step = 1.0 * dt;  // rad per period: 1 rad/s
  for (int i = 0; i < kUpperJoints; ++i) {
    upper_[i] += std::clamp(upper_goal_[i] - upper_[i], -max_step, max_step);
  }
}

bool GaitSchedule::advance() {
  step_upper();
  if (--segment_left_ > 0) return false;
  next_segment();
  return true;
}

}  // namespace vla::sim::loco
