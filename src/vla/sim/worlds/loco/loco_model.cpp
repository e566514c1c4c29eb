#include "vla/sim/worlds/loco/loco_model.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "vla/sim/worlds/loco/loco_layout.h"
#include "vla/sim/worlds/loco/loco_mjcf.h"
#include "vla/sim/worlds/loco/loco_robot.h"

namespace vla::sim::loco {
namespace {

using mjcf::num;
using mjcf::vec;
std::string rgba(const std::array<double, 3>& c) {
  return vec(c[0], c[1], c[2]) + " 1";
}
// Camera xyaxes looking from `eye` at `at` with world z up (image right, image up).
std::string look_at(const std::array<double, 3>& eye, const std::array<double, 3>& at) {
  double f[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
  const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& v : f) v /= fn;
  const double rn = std::hypot(f[0], f[1]);
  const double r[3] = {f[1] / rn, -f[0] / rn, 0.0};  // f × z
  const double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                       r[0] * f[1] - r[1] * f[0]};
  return vec(r[0], r[1], r[2]) + " " + vec(u[0], u[1], u[2]);
}
std::string quat_z(double yaw) {
  return num(std::cos(yaw / 2)) + " 0 0 " + num(std::sin(yaw / 2));
}

void header(std::ostringstream& out, const LocoModelOptions& o, const RobotXml& robot) {
  out << "<mujoco model=\"loco\">\n  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
      << "  <option timestep=\"" << num(o.timestep_s)
      << "\" integrator=\"Euler\" cone=\"pyramidal\" iterations=\"20\" tolerance=\"1e-6\"/>\n"
      << "  <size njmax=\"800\" nconmax=\"200\"/>\n"
      << "  <visual>\n    <global offwidth=\"" << o.offscreen_width << "\" offheight=\""
      << o.offscreen_height << "\"/>\n"
      << "    <quality shadowsize=\"0\" offsamples=\"0\"/>\n"
      << "    <map znear=\"0.02\" zfar=\"12\"/>\n"
      << "    <headlight ambient=\"0.45 0.45 0.45\" diffuse=\"0.35 0.35 0.35\" specular=\"0 0 "
         "0\"/>\n"
      << "  </visual>\n  <default>\n    <geom solref=\"0.01 1\"/>\n"
      << robot.defaults << "  </default>\n"
      << "  <asset>\n"
      << "    <texture name=\"sky\" type=\"skybox\" builtin=\"flat\" rgb1=\"0.86 0.88 0.9\" "
         "rgb2=\"0.86 0.88 0.9\" width=\"16\" height=\"16\"/>\n"
      << "    <texture name=\"tiles\" type=\"2d\" builtin=\"checker\" rgb1=\"0.62 0.6 0.56\" "
         "rgb2=\"0.55 0.53 0.5\" width=\"64\" height=\"64\"/>\n"
      << "    <material name=\"floor\" texture=\"tiles\" texrepeat=\"12 12\" specular=\"0.05\"/>\n"
      << "  </asset>\n";
}

void footer(std::ostringstream& out, const RobotXml& robot) {
  out << "  </worldbody>\n  <actuator>\n"
      << robot.actuators << "  </actuator>\n  <equality>\n"
      << robot.equality << "  </equality>\n</mujoco>\n";
}

std::string box(const std::string& name, const std::array<double, 3>& half,
                const std::array<double, 3>& pos, const std::array<double, 3>& rgb,
                const std::string& extra = "") {
  return "      <geom name=\"" + name + "\" type=\"box\" size=\"" + vec(half[0], half[1], half[2]) +
         "\" pos=\"" + vec(pos[0], pos[1], pos[2]) + "\" rgba=\"" + rgba(rgb) + "\"" + extra +
         "/>\n";
}

// A cart: a deck at hip height on four low-friction casters, a handle bar at its -x end at
// hand height. It rolls (slides) freely on the floor; pushing it is sustained locomotion.
void cart_xml(std::ostringstream& out, const Prop& p) {
  const auto& h = p.half;
  out << "    <body name=\"cart\" pos=\"" << vec(p.x, p.y, 0.0) << "\" quat=\"" << quat_z(p.yaw)
      << "\">\n      <freejoint name=\"cart_free\"/>\n"
      << box("cart_deck", h, {0, 0, kCartDeckTopM - h[2]}, p.rgb, " mass=\"3\"");
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      out << "      <geom type=\"capsule\" size=\"0.012\" fromto=\""
          << vec(sx * (h[0] - 0.03), sy * (h[1] - 0.03), 0.05) << " "
          << vec(sx * (h[0] - 0.03), sy * (h[1] - 0.03), 0.28)
          << "\" rgba=\"0.3 0.3 0.3 1\" mass=\"0.2\"/>\n"
          << "      <geom name=\"cart_wheel" << (sx > 0 ? 1 : 0) << (sy > 0 ? 1 : 0)
          << "\" type=\"sphere\" size=\"0.04\" pos=\""
          << vec(sx * (h[0] - 0.03), sy * (h[1] - 0.03), 0.04)
          << "\" rgba=\"0.1 0.1 0.1 1\" friction=\"0.02 0.001 0.0001\" mass=\"0.1\"/>\n";
    }
  }
  // Handle: two uprights and a bar across, 0.6 m above the floor.
  for (double sy : {-1.0, 1.0}) {
    out << "      <geom type=\"capsule\" size=\"0.012\" fromto=\""
        << vec(-h[0], sy * (h[1] - 0.02), 0.31) << " " << vec(-h[0] - 0.04, sy * (h[1] - 0.02), 0.6)
        << "\" rgba=\"0.3 0.3 0.3 1\" mass=\"0.1\"/>\n";
  }
  out << "      <geom name=\"cart_handle\" type=\"capsule\" size=\"0.016\" fromto=\""
      << vec(-h[0] - 0.04, -(h[1] - 0.02), 0.6) << " " << vec(-h[0] - 0.04, h[1] - 0.02, 0.6)
      << "\" rgba=\"0.9 0.9 0.9 1\" mass=\"0.1\"/>\n    </body>\n";
}

// An open box on the floor: a bottom and four walls.
void container_xml(std::ostringstream& out, const Prop& p) {
  const auto& h = p.half;
  const double t = 0.01;
  out << "    <body name=\"container\" pos=\"" << vec(p.x, p.y, 0.0) << "\" quat=\""
      << quat_z(p.yaw) << "\">\n"
      << box("container_bottom", {h[0], h[1], t}, {0, 0, t}, p.rgb)
      << box("container_wall0", {t, h[1], h[2]}, {h[0] - t, 0, h[2]}, p.rgb)
      << box("container_wall1", {t, h[1], h[2]}, {-h[0] + t, 0, h[2]}, p.rgb)
      << box("container_wall2", {h[0], t, h[2]}, {0, h[1] - t, h[2]}, p.rgb)
      << box("container_wall3", {h[0], t, h[2]}, {0, -h[1] + t, h[2]}, p.rgb) << "    </body>\n";
}

void prop_xml(std::ostringstream& out, const Prop& p) {
  const auto& h = p.half;
  switch (p.kind) {
    case PropKind::kCart:
      cart_xml(out, p);
      return;
    case PropKind::kContainer:
      container_xml(out, p);
      return;
    case PropKind::kShelf:
      out << "    <body name=\"shelf\" pos=\"" << vec(p.x, p.y, 0.0) << "\" quat=\""
          << quat_z(p.yaw) << "\">\n"
          << box("shelf_body", h, {0, 0, h[2]}, p.rgb) << "    </body>\n";
      return;
    case PropKind::kMark:
      out << "    <geom name=\"mark\" type=\"cylinder\" size=\"" << num(h[0]) << " 0.002\" pos=\""
          << vec(p.x, p.y, 0.002) << "\" rgba=\"" << rgba(p.rgb)
          << "\" contype=\"0\" conaffinity=\"0\"/>\n";
      return;
    case PropKind::kBox:
    case PropKind::kBag: {
      // The bag sits on the shelf; the box on the floor. Both are light enough for one arm.
      const double z = p.kind == PropKind::kBag ? kShelfTopM + h[2] : h[2];
      out << "    <body name=\"" << p.name << "\" pos=\"" << vec(p.x, p.y, z + 0.002)
          << "\" quat=\"" << quat_z(p.yaw) << "\">\n      <freejoint name=\"" << p.name
          << "_free\"/>\n"
          << box(p.name + "_body", h, {0, 0, 0}, p.rgb,
                 p.kind == PropKind::kBag ? " mass=\"0.3\" friction=\"1.2 0.02 0.002\""
                                          : " mass=\"0.5\" friction=\"1.2 0.02 0.002\"");
      if (p.kind == PropKind::kBag) {  // a loop handle on top, for looks
        out << "      <geom type=\"capsule\" size=\"0.008\" fromto=\"" << vec(0, -0.05, h[2]) << " "
            << vec(0, 0.05, h[2] + 0.04)
            << "\" rgba=\"0.2 0.2 0.2 1\" contype=\"0\" conaffinity=\"0\" mass=\"0.01\"/>\n";
      }
      out << "    </body>\n";
      return;
    }
  }
}

}  // namespace

std::string gait_model_xml(const LocoModelOptions& options) {
  const RobotXml robot = robot_xml(0.0, 0.0, 0.0);
  std::ostringstream out;
  header(out, options, robot);
  out << "  <worldbody>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"50 50 0.1\" material=\"floor\" "
         "friction=\"1 0.01 0.001\"/>\n"
      << robot.body;
  footer(out, robot);
  return out.str();
}

std::string scene_model_xml(const LocoScene& scene, const LocoModelOptions& options) {
  const RobotXml robot = robot_xml(scene.robot_x, scene.robot_y, scene.robot_yaw);
  std::ostringstream out;
  header(out, options, robot);
  const double hx = scene.room_half_x, hy = scene.room_half_y;
  out << "  <worldbody>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"" << vec(hx, hy, 0.1)
      << "\" material=\"floor\" friction=\"1 0.01 0.001\"/>\n"
      << "    <light name=\"ceiling\" pos=\"0 0 3\" dir=\"0 0 -1\" diffuse=\"0.5 0.5 0.5\" "
         "castshadow=\"false\"/>\n";
  const std::array<double, 3> wall = {0.8, 0.8, 0.78};
  out << box("wall_n", {hx, 0.05, 0.6}, {0, hy + 0.05, 0.6}, wall)
      << box("wall_s", {hx, 0.05, 0.6}, {0, -hy - 0.05, 0.6}, wall)
      << box("wall_e", {0.05, hy, 0.6}, {hx + 0.05, 0, 0.6}, wall)
      << box("wall_w", {0.05, hy, 0.6}, {-hx - 0.05, 0, 0.6}, wall);
  // Overview for people (reports, GIFs): from behind the start, above head height.
  const std::array<double, 3> eye = {scene.robot_x - 1.4, scene.robot_y - 1.4, 1.9};
  out << "    <camera name=\"overview\" pos=\"" << vec(eye[0], eye[1], eye[2]) << "\" xyaxes=\""
      << look_at(eye, {scene.robot_x + 0.5, scene.robot_y, 0.2}) << "\" fovy=\"60\"/>\n";
  for (const Prop& p : scene.props) prop_xml(out, p);
  out << robot.body;
  footer(out, robot);
  return out.str();
}

}  // namespace vla::sim::loco
