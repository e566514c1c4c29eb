#include "vla/sim/worlds/nav/nav_env.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/sim/worlds/nav/instructions.h"
#include "vla/sim/worlds/nav/nav_model.h"

namespace vla::sim::nav {
namespace {

constexpr double kRobotRadius = 0.2;

double round2(double x) {
  return std::round(x * 100.0) / 100.0;
}

// Horizontal distance from (px, py) to a target's footprint.
double footprint_distance(const PlacedObject& o, double px, double py) {
  const double dx = px - o.x, dy = py - o.y;
  if (o.circle) return std::max(0.0, std::hypot(dx, dy) - o.half_x);
  const double c = std::cos(-o.yaw), s = std::sin(-o.yaw);
  const double lx = c * dx - s * dy, ly = s * dx + c * dy;
  const double ex = std::max(0.0, std::abs(lx) - o.half_x);
  const double ey = std::max(0.0, std::abs(ly) - o.half_y);
  return std::hypot(ex, ey);
}

double segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double vx = bx - ax, vy = by - ay;
  const double len2 = vx * vx + vy * vy;
  const double t = len2 > 0 ? std::clamp(((px - ax) * vx + (py - ay) * vy) / len2, 0.0, 1.0) : 0;
  return std::hypot(px - (ax + t * vx), py - (ay + t * vy));
}

bool overlaps(const Rect& a, const Rect& b, double gap) {
  return std::abs(a.cx - b.cx) < a.hx + b.hx + gap && std::abs(a.cy - b.cy) < a.hy + b.hy + gap;
}

}  // namespace

struct NavEnv::Ids {
  int robot_body = -1;
  int qpos_x = 0, qpos_y = 0, qpos_yaw = 0;
  int dof_x = 0, dof_y = 0, dof_yaw = 0;
  int act_x = 0, act_y = 0, act_yaw = 0;
  int front_camera = -1;
  std::map<std::string, int> body;  // furniture and targets
  std::vector<int> room_lights;     // per layout room
};

std::string to_string(NavCategory category) {
  switch (category) {
    case NavCategory::kNoTarget:
      return "no_target";
    case NavCategory::kStop:
      return "stop";
    case NavCategory::kMoveForward:
      return "move_forward";
    case NavCategory::kRotateLeft:
      return "rotate_left";
    case NavCategory::kRotateRight:
      return "rotate_right";
  }
  return "?";
}

void NavConfig::validate() const {
  auto bad = [](const std::string& m) { throw_bad_config("nav config: " + m); };
  if (image_width < 8 || image_width > 1024 || image_height < 8 || image_height > 1024) {
    bad("image_width/image_height must be in [8, 1024]");
  }
  if (!(fovy_deg > 10 && fovy_deg < 150)) bad("fovy_deg must be in (10, 150)");
  if (!(control_hz > 0)) bad("control_hz must be > 0");
  if (!(physics_hz >= 200)) bad("physics_hz must be >= 200 (contacts need small steps)");
  const double ratio = physics_hz / control_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) {
    bad("physics_hz must be a whole multiple of control_hz");
  }
  if (!(centre_band > 0 && centre_band < 1)) bad("centre_band must be in (0, 1)");
  if (!(stop_radius_m >= 0)) bad("stop_radius_m must be >= 0");
  if (max_command_steps <= 0 || max_twist_steps <= 0) bad("max_*_steps must be > 0");
}

NavEnv::NavEnv(const NavConfig& config) : config_(config), controller_(config.drive) {
  config_.validate();
  substeps_ = static_cast<int>(std::lround(config_.physics_hz / config_.control_hz));
  NavModelOptions options;
  options.timestep_s = 1.0 / config_.physics_hz;
  options.fovy_deg = config_.fovy_deg;
  options.offscreen_width = std::max(640, config_.image_width);  // room for chase views
  options.offscreen_height = std::max(480, config_.image_height);
  model_ = Model::from_xml(nav_model_xml(options), "<nav world>");
  data_ = std::make_unique<Data>(model_);
  const mjModel* m = model_->get();

  ids_ = std::make_unique<Ids>();
  ids_->robot_body = model_->body_id(kRobotBody);
  auto joint = [&](const char* name, int& qpos, int& dof) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name);
    qpos = m->jnt_qposadr[j];
    dof = m->jnt_dofadr[j];
  };
  joint("root_x", ids_->qpos_x, ids_->dof_x);
  joint("root_y", ids_->qpos_y, ids_->dof_y);
  joint("root_yaw", ids_->qpos_yaw, ids_->dof_yaw);
  ids_->act_x = model_->actuator_id("drive_x");
  ids_->act_y = model_->actuator_id("drive_y");
  ids_->act_yaw = model_->actuator_id("drive_yaw");
  ids_->front_camera = model_->camera_id(kFrontCamera);
  for (const auto& f : furniture_pool()) ids_->body[f.name] = model_->body_id(f.name);
  for (const auto& t : target_specs()) ids_->body[t.name] = model_->body_id(t.name);
  for (const auto& room : ward_layout().rooms) {
    ids_->room_lights.push_back(mj_name2id(m, mjOBJ_LIGHT, ("light_" + room.name).c_str()));
  }
  base_mat_rgba_.assign(m->mat_rgba, m->mat_rgba + 4 * m->nmat);
  base_light_diffuse_.assign(m->light_diffuse, m->light_diffuse + 3 * m->nlight);
  if (config_.render) {
    renderer_ = std::make_unique<Renderer>(model_, config_.image_width, config_.image_height);
  }
}

NavEnv::~NavEnv() = default;

const Room& NavEnv::room() const {
  return ward_layout().rooms[room_index_];
}

void NavEnv::randomize_appearance(Rng& rng) {
  mjModel* m = model_->mutable_get();
  const int keep_black = mj_name2id(m, mjOBJ_MATERIAL, "ball_black");
  const int keep_red = mj_name2id(m, mjOBJ_MATERIAL, "medkit_red");
  for (int i = 0; i < m->nmat; ++i) {
    const double gain = (i == keep_black || i == keep_red) ? 1.0 : rng.uniform(0.9, 1.08);
    for (int c = 0; c < 3; ++c) {
      const double jitter = (i == keep_black || i == keep_red) ? 0.0 : rng.uniform(-0.03, 0.03);
      m->mat_rgba[4 * i + c] =
          static_cast<float>(std::clamp(base_mat_rgba_[4 * i + c] * gain + jitter, 0.0, 1.0));
    }
  }
  // Lighting: brightness and a slightly warm or cool tint per light; shadows from the room light.
  for (int l = 0; l < m->nlight; ++l) {
    const double gain = rng.uniform(0.75, 1.25);
    const double warm = rng.uniform(-0.05, 0.05);
    m->light_diffuse[3 * l + 0] = static_cast<float>(base_light_diffuse_[3 * l + 0] * gain + warm);
    m->light_diffuse[3 * l + 1] = static_cast<float>(base_light_diffuse_[3 * l + 1] * gain);
    m->light_diffuse[3 * l + 2] = static_cast<float>(base_light_diffuse_[3 * l + 2] * gain - warm);
    m->light_castshadow[l] = 0;
  }
  // Only the episode room's light is on: the others are behind walls, and every light costs
  // a pass in the software renderer.
  for (std::size_t r = 0; r < ids_->room_lights.size(); ++r) {
    m->light_active[ids_->room_lights[r]] = r == room_index_ ? 1 : 0;
  }
  const float ambient = static_cast<float>(rng.uniform(0.18, 0.3));
  for (int c = 0; c < 3; ++c) m->vis.headlight.ambient[c] = ambient;
}

void NavEnv::set_mocap(const std::string& body, double x, double y, double yaw, bool present) {
  const mjModel* m = model_->get();
  const int mocap = m->body_mocapid[ids_->body.at(body)];
  mjData* d = data_->get();
  d->mocap_pos[3 * mocap + 0] = present ? x : 0.0;
  d->mocap_pos[3 * mocap + 1] = present ? y : 0.0;
  d->mocap_pos[3 * mocap + 2] = present ? 0.0 : kHiddenZ;
  d->mocap_quat[4 * mocap + 0] = std::cos(yaw / 2);
  d->mocap_quat[4 * mocap + 1] = 0.0;
  d->mocap_quat[4 * mocap + 2] = 0.0;
  d->mocap_quat[4 * mocap + 3] = std::sin(yaw / 2);
}

void NavEnv::place_objects(Rng& rng) {
  const Layout& layout = ward_layout();
  const Room& r = layout.rooms[room_index_];
  const Rect& b = r.bounds;
  objects_.clear();

  // Furniture against the three walls without the door, never overlapping.
  std::vector<Rect> taken;
  for (const FurnitureSpec& f : furniture_pool()) {
    PlacedObject placed{f.name};
    if (rng.bernoulli(0.7)) {
      for (int attempt = 0; attempt < 30 && !placed.present; ++attempt) {
        const int wall = static_cast<int>(rng.uniform_int(0, 2));  // 0 far wall, 1 west, 2 east
        const double against = 0.03;
        Rect fp;
        double yaw = 0;
        if (wall == 0) {
          const bool far_is_north = r.door_south;
          const double x =
              rng.uniform(b.x0() + f.half_length + 0.05, b.x1() - f.half_length - 0.05);
          const double y =
              far_is_north ? b.y1() - f.half_depth - against : b.y0() + f.half_depth + against;
          yaw = far_is_north ? std::numbers::pi : 0.0;  // local +y (the front) faces into the room
          fp = Rect{x, y, f.half_length, f.half_depth};
        } else {
          const bool west = wall == 1;
          const double y =
              rng.uniform(b.y0() + f.half_length + 0.05, b.y1() - f.half_length - 0.05);
          const double x = west ? b.x0() + f.half_depth + against : b.x1() - f.half_depth - against;
          yaw = west ? -std::numbers::pi / 2 : std::numbers::pi / 2;
          fp = Rect{x, y, f.half_depth, f.half_length};
        }
        // Keep the door and the strip in front of it free.
        const double door_y = r.door_south ? b.y0() : b.y1();
        const Rect door{(r.door_x0 + r.door_x1) / 2, door_y, (r.door_x1 - r.door_x0) / 2 + 0.2,
                        0.9};
        bool clash = overlaps(fp, door, 0.0);
        for (const Rect& t : taken) clash = clash || overlaps(fp, t, 0.08);
        if (clash) continue;
        taken.push_back(fp);
        placed = PlacedObject{f.name, true, fp.cx, fp.cy, yaw, fp.hx, fp.hy, false};
      }
    }
    set_mocap(f.name, placed.x, placed.y, placed.yaw, placed.present);
    objects_.push_back(placed);
  }

  // The open middle of the room, where the robot and the targets go.
  const double band = layout.furniture_band, door_margin = 0.6;
  Rect interior;
  const double y0 = b.y0() + (r.door_south ? door_margin : band);
  const double y1 = b.y1() - (r.door_south ? band : door_margin);
  interior = Rect{b.cx, (y0 + y1) / 2, b.hx - band, (y1 - y0) / 2};
  auto sample_in = [&](double margin, double& x, double& y) {
    x = rng.uniform(interior.x0() + margin, interior.x1() - margin);
    y = rng.uniform(interior.y0() + margin, interior.y1() - margin);
  };

  Pose2 robot;
  sample_in(kRobotRadius, robot.x, robot.y);
  robot.yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);

  const TargetSpec& goal_spec = target_spec(task_.target);
  const double goal_r =
      goal_spec.shape == TargetShape::kCircle ? goal_spec.radius : goal_spec.half_x;
  double gx = 0, gy = 0;
  for (int attempt = 0; attempt < 500; ++attempt) {
    sample_in(goal_r + 0.05, gx, gy);
    const double dist = std::hypot(gx - robot.x, gy - robot.y);
    if (dist >= 1.2 && dist <= 5.0) break;
  }

  for (const TargetSpec& t : target_specs()) {
    PlacedObject placed{t.name};
    placed.circle = t.shape == TargetShape::kCircle;
    placed.half_x = placed.circle ? t.radius : t.half_x;
    placed.half_y = placed.circle ? t.radius : t.half_y;
    placed.yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);
    if (t.name == task_.target) {
      placed.present = true;
      placed.x = gx;
      placed.y = gy;
    } else if (rng.bernoulli(0.6)) {
      const double r_t = placed.circle ? t.radius : std::hypot(t.half_x, t.half_y);
      for (int attempt = 0; attempt < 100 && !placed.present; ++attempt) {
        double x, y;
        sample_in(r_t + 0.05, x, y);
        if (segment_distance(x, y, robot.x, robot.y, gx, gy) < 0.9 + r_t) continue;
        if (std::hypot(x - gx, y - gy) < 0.8) continue;
        bool clash = std::hypot(x - robot.x, y - robot.y) < 0.7;
        for (const PlacedObject& o : objects_) {
          const bool is_target = o.name == "ball" || o.name == "medkit" || o.name == "trash_bin";
          if (is_target && o.present && std::hypot(x - o.x, y - o.y) < 0.7) clash = true;
        }
        if (clash) continue;
        placed.present = true;
        placed.x = x;
        placed.y = y;
      }
    }
    set_mocap(t.name, placed.x, placed.y, placed.yaw, placed.present);
    objects_.push_back(placed);
  }

  mjData* d = data_->get();
  d->qpos[ids_->qpos_x] = robot.x;
  d->qpos[ids_->qpos_y] = robot.y;
  d->qpos[ids_->qpos_yaw] = robot.yaw;
}

Observation NavEnv::reset(std::uint64_t seed, const TaskSpec& task) {
  target_spec(task.target);  // validates the name
  task_ = task;
  if (task_.instruction.empty()) {
    task_.instruction = sample_instruction(
        task.target,
        task.held_out_instructions ? InstructionSplit::kHeldOut : InstructionSplit::kTrain, seed);
  }
  max_steps_ = task.max_steps > 0                                       ? task.max_steps
               : task.action_interface == ActionInterface::kJsonCommand ? config_.max_command_steps
                                                                        : config_.max_twist_steps;
  Rng rng(mix_seed(seed, 0x6E6176));  // "nav"
  room_index_ = static_cast<std::size_t>(rng.uniform_int(0, 3));
  mj_resetData(model_->get(), data_->get());
  randomize_appearance(rng);
  place_objects(rng);
  mj_forward(model_->get(), data_->get());
  controller_ = DriveController(config_.drive);
  steps_ = 0;
  done_ = false;
  path_.assign(1, robot_pose());
  return observe(config_.render_depth ? &depth_ : nullptr);
}

Pose2 NavEnv::robot_pose() const {
  const mjData* d = data_->get();
  return Pose2{d->qpos[ids_->qpos_x], d->qpos[ids_->qpos_y], wrap_angle(d->qpos[ids_->qpos_yaw])};
}

bool NavEnv::robot_in_contact() const {
  const mjModel* m = model_->get();
  const mjData* d = data_->get();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (m->geom_bodyid[c.geom1] == ids_->robot_body ||
        m->geom_bodyid[c.geom2] == ids_->robot_body) {
      return true;
    }
  }
  return false;
}

bool NavEnv::place_robot(const Pose2& pose) {
  if (!room().bounds.contains(pose.x, pose.y)) return false;
  mjData* d = data_->get();
  const Pose2 before = robot_pose();
  d->qpos[ids_->qpos_x] = pose.x;
  d->qpos[ids_->qpos_y] = pose.y;
  d->qpos[ids_->qpos_yaw] = pose.yaw;
  d->qvel[ids_->dof_x] = d->qvel[ids_->dof_y] = d->qvel[ids_->dof_yaw] = 0.0;
  mj_forward(model_->get(), d);
  if (robot_in_contact()) {
    d->qpos[ids_->qpos_x] = before.x;
    d->qpos[ids_->qpos_y] = before.y;
    d->qpos[ids_->qpos_yaw] = before.yaw;
    mj_forward(model_->get(), d);
    return false;
  }
  controller_ = DriveController(config_.drive);
  return true;
}

void NavEnv::physics_step(const Twist& twist) {
  mjData* d = data_->get();
  const double yaw = d->qpos[ids_->qpos_yaw];
  d->ctrl[ids_->act_x] = twist.v * std::cos(yaw);
  d->ctrl[ids_->act_y] = twist.v * std::sin(yaw);
  d->ctrl[ids_->act_yaw] = twist.omega;
  mj_step(model_->get(), d);
}

TargetView NavEnv::view(const std::string& target) const {
  const TargetSpec& spec = target_spec(target);
  TargetView out;
  const PlacedObject* object = nullptr;
  for (const auto& o : objects_) {
    if (o.name == target) object = &o;
  }
  if (object == nullptr || !object->present) return out;
  out.present = true;

  const mjModel* m = model_->get();
  const mjData* d = data_->get();
  const int cam = ids_->front_camera;
  const double* cp = d->cam_xpos + 3 * cam;
  const double* R = d->cam_xmat + 9 * cam;  // columns: camera x (right), y (up), z (backward)
  const double p[3] = {object->x, object->y, spec.centre_z};
  const double rel[3] = {p[0] - cp[0], p[1] - cp[1], p[2] - cp[2]};
  const double lx = rel[0] * R[0] + rel[1] * R[3] + rel[2] * R[6];
  const double ly = rel[0] * R[1] + rel[1] * R[4] + rel[2] * R[7];
  const double lz = rel[0] * R[2] + rel[1] * R[5] + rel[2] * R[8];
  const double depth = -lz;
  const double focal =
      0.5 / std::tan(m->cam_fovy[cam] * std::numbers::pi / 360.0);  // in image heights
  const double aspect = static_cast<double>(config_.image_width) / config_.image_height;
  out.in_front = depth > 0.01;
  if (out.in_front) {
    out.u = 0.5 + focal * lx / depth / aspect;
    out.v = 0.5 - focal * ly / depth;
    out.in_image = out.u >= 0 && out.u <= 1 && out.v >= 0 && out.v <= 1;
  }
  const Pose2 pose = robot_pose();
  out.bearing_rad = wrap_angle(std::atan2(rel[1], rel[0]) - pose.yaw);
  out.distance_m = footprint_distance(*object, cp[0], cp[1]);

  // Occlusion: rays from the camera to the centre, the two sides and the top of the target.
  const double horizontal = std::max(1e-9, std::hypot(rel[0], rel[1]));
  const double side[2] = {-rel[1] / horizontal, rel[0] / horizontal};
  const double reach =
      0.7 * std::min(object->half_x, object->circle ? object->half_x : object->half_y);
  const double samples[4][3] = {{p[0], p[1], p[2]},
                                {p[0] + side[0] * reach, p[1] + side[1] * reach, p[2]},
                                {p[0] - side[0] * reach, p[1] - side[1] * reach, p[2]},
                                {p[0], p[1], p[2] + 0.35 * spec.height}};
  const int target_body = ids_->body.at(target);
  int seen = 0;
  for (const auto& s : samples) {
    const mjtNum vec[3] = {s[0] - cp[0], s[1] - cp[1], s[2] - cp[2]};
    int geom = -1;
    const mjtNum hit = mj_ray(m, d, cp, vec, nullptr, 1, ids_->robot_body, &geom);
    if (hit >= 0 && geom >= 0 && m->geom_bodyid[geom] == target_body) ++seen;
  }
  out.occluded = seen == 0;
  out.visible = out.in_image && !out.occluded;
  return out;
}

NavCategory NavEnv::category(const TargetView& v) const {
  if (!v.visible) return NavCategory::kNoTarget;
  if (v.u < 0.5 - config_.centre_band / 2) return NavCategory::kRotateLeft;
  if (v.u > 0.5 + config_.centre_band / 2) return NavCategory::kRotateRight;
  return round2(v.distance_m) <= config_.stop_radius_m ? NavCategory::kStop
                                                       : NavCategory::kMoveForward;
}

bool NavEnv::success() const {
  const TargetView v = goal_view();
  return v.visible && std::abs(v.u - 0.5) <= config_.centre_band / 2 &&
         v.distance_m <= config_.stop_radius_m + config_.success_tolerance_m;
}

Observation NavEnv::observe(DepthImage* depth) {
  Observation obs;
  const mjData* d = data_->get();
  const Pose2 pose = robot_pose();
  const Twist& twist = controller_.setpoint();
  obs.state = {pose.x, pose.y, pose.yaw, twist.v, twist.omega};
  obs.instruction = task_.instruction;
  obs.time_s = d->time;
  if (!renderer_) return obs;
  DepthImage local;
  DepthImage* target = depth != nullptr ? depth : (config_.render_depth ? &local : nullptr);
  obs.images["front"] = renderer_->render(data_->get(), ids_->front_camera, target);
  if (config_.render_depth && target != nullptr) {
    Image gray(target->width, target->height, 1);
    for (std::size_t i = 0; i < target->metres.size(); ++i) {
      gray.pixels[i] = static_cast<std::uint8_t>(
          std::clamp(std::lround(target->metres[i] * kDepthScale), 0L, 255L));
    }
    obs.images["front_depth"] = std::move(gray);
  }
  return obs;
}

Image NavEnv::render_camera(const std::string& camera, int width, int height) {
  if (!extra_renderer_ || extra_renderer_->width() != width ||
      extra_renderer_->height() != height) {
    extra_renderer_ = std::make_unique<Renderer>(model_, width, height);
  }
  return extra_renderer_->render(data_->get(), camera);
}

StepResult NavEnv::finish_step(int control_steps, bool clamped, bool collided) {
  mj_forward(model_->get(), data_->get());  // positions after the last step, for views and images
  ++steps_;
  StepResult result;
  result.observation = observe(config_.render_depth ? &depth_ : nullptr);
  const bool ok = success();
  const bool truncated = !ok && steps_ >= max_steps_;
  result.reward = ok ? 1.0 : 0.0;
  result.done = ok || truncated;
  result.success = ok;
  result.truncated = truncated;
  result.collision = collided;
  result.control_steps = control_steps;
  result.clamped = clamped;
  result.time_s = data_->get()->time;
  done_ = result.done;
  return result;
}

StepResult NavEnv::step(const Action& action) {
  // A rejected action changes nothing in the world but uses one step of the budget, so a
  // policy that only emits garbage still reaches the end of its episode.
  auto rejected = [&](const std::string& reason) {
    StepResult r;
    if (!done_) ++steps_;
    const bool truncated = !done_ && steps_ >= max_steps_;
    done_ = done_ || truncated;
    r.observation = observe(config_.render_depth ? &depth_ : nullptr);
    r.done = done_;
    r.rejected = true;
    r.reason = reason;
    r.truncated = truncated;
    r.time_s = data_->get()->time;
    return r;
  };
  if (done_) return rejected("the episode is over; call reset()");
  const double dt = 1.0 / config_.physics_hz;
  bool collided = false;

  if (task_.action_interface == ActionInterface::kJsonCommand) {
    const JsonCommandParse parsed = parse_json_command(action.text, config_.command_limits);
    if (!parsed.command) return rejected(parsed.reason);
    controller_.start(*parsed.command, robot_pose());
    const double start_time = data_->get()->time;
    int control_steps = 0;
    while (!controller_.finished() && !collided) {
      for (int s = 0; s < substeps_; ++s) {
        physics_step(collided ? Twist{} : controller_.update_command(robot_pose(), dt));
        if (!collided && robot_in_contact()) {
          collided = true;  // stop at once; finish the control period with zero setpoint
          controller_.halt();
        }
      }
      ++control_steps;
      path_.push_back(robot_pose());
      if (data_->get()->time - start_time > config_.max_command_s) controller_.halt();
    }
    return finish_step(control_steps, false, collided);
  }

  if (action.values.size() != 2) {
    return rejected("twist action needs 2 values [v, omega], got " +
                    std::to_string(action.values.size()));
  }
  if (!std::isfinite(action.values[0]) || !std::isfinite(action.values[1])) {
    return rejected("twist action values must be finite");
  }
  const Twist desired{action.values[0], action.values[1]};
  const bool clamped = std::abs(desired.v) > config_.drive.max_speed_mps ||
                       std::abs(desired.omega) > config_.drive.max_yaw_rate_rps;
  for (int s = 0; s < substeps_; ++s) {
    physics_step(collided ? Twist{} : controller_.update_twist(desired, dt));
    if (!collided && robot_in_contact()) {
      collided = true;
      controller_.halt();
    }
  }
  path_.push_back(robot_pose());
  return finish_step(1, clamped, collided);
}

const NavEnv& as_nav(const Env& env) {
  const auto* nav = dynamic_cast<const NavEnv*>(&env);
  if (!nav) throw Error(ErrorCategory::kInternal, "nav world: the env was not made by nav");
  return *nav;
}

}  // namespace vla::sim::nav
