#include "vla/sim/worlds/tabletop/tabletop_model.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}
std::string vec(double a, double b, double c) {
  return num(a) + " " + num(b) + " " + num(c);
}
std::string rgba(const std::array<double, 3>& c, double alpha = 1.0) {
  return num(c[0]) + " " + num(c[1]) + " " + num(c[2]) + " " + num(alpha);
}
std::array<double, 3> shade(const std::array<double, 3>& c, double f) {
  return {c[0] * f, c[1] * f, c[2] * f};
}

// Camera xyaxes looking from `eye` at `at` with world z up (image right, image up).
std::string look_at(const std::array<double, 3>& eye, const std::array<double, 3>& at) {
  double f[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
  const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& v : f) v /= fn;
  double r[3] = {f[1], -f[0], 0.0};  // f × z
  const double rn = std::hypot(r[0], r[1]);
  r[0] /= rn;
  r[1] /= rn;
  const double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                       r[0] * f[1] - r[1] * f[0]};
  return vec(r[0], r[1], r[2]) + " " + vec(u[0], u[1], u[2]);
}

// A visual-only geom: never collides, no mass.
const char* kVisual = " contype=\"0\" conaffinity=\"0\" group=\"1\" density=\"0\"";

// An upright cylinder (cylinder, tape roll). MuJoCo 2.2 collides a cylinder with a box through
// the general convex collider, one contact point at a time, so a cylinder standing on a cube or
// on the bin floor rocks, slides and can be flung off (mujoco issue #420). The cylinder geom
// therefore stops above its bottom face and two square feet, inscribed in that face at 0° and
// 45° (no mass), carry it: box-box and box-plane contacts are multi-point, so it stands on an
// octagonal support like the real flat face. The feet are 8 mm thick: with 2 mm feet, tape rolls
// dropped into the bin were sometimes shot out of it sideways.
void round_body(std::ostringstream& out, const std::string& g, const TabletopObject& o,
                const std::string& colour, int density) {
  const double r = o.size_m / 2, h = o.height_m / 2, foot = 0.004;
  out << g << "body\" type=\"cylinder\" size=\"" << num(r) << " " << num(h - foot)
      << "\" pos=\"0 0 " << num(foot) << "\" rgba=\"" << colour << "\" density=\"" << density
      << "\"/>\n";
  const double a = 0.98 * r / std::numbers::sqrt2;  // just inside the round face
  for (int k = 0; k < 2; ++k) {
    out << g << "foot" << k << "\" type=\"box\" size=\"" << vec(a, a, foot) << "\" pos=\"0 0 "
        << num(-h + foot) << "\" euler=\"0 0 " << num(k * std::numbers::pi / 4) << "\" rgba=\""
        << colour << "\" density=\"0\"/>\n";
  }
}

void object_body(std::ostringstream& out, const TabletopObject& o) {
  out << "    <body name=\"" << o.name << "\" pos=\""
      << vec(o.position[0], o.position[1], o.position[2]) << "\" quat=\""
      << num(std::cos(o.yaw_rad / 2)) << " 0 0 " << num(std::sin(o.yaw_rad / 2)) << "\">\n";
  out << "      <freejoint name=\"" << o.name << "_free\"/>\n";
  const std::string colour = rgba(o.rgb);
  const double h = o.height_m / 2;
  const std::string g = "      <geom name=\"" + o.name + "_";
  if (o.kind == kCube) {
    out << g << "body\" type=\"box\" size=\"" << vec(o.size_m / 2, o.size_m / 2, h) << "\" rgba=\""
        << colour << "\" density=\"500\"/>\n";
  } else if (o.kind == kCylinder) {
    round_body(out, g, o, colour, 500);
  } else if (o.kind == kTape) {
    // Collides as a solid short cylinder; the cardboard core and the dark hole make it read
    // as a roll of tape from above and from the side.
    const double r = o.size_m / 2;
    round_body(out, g, o, colour, 400);
    out << "      <geom type=\"cylinder\" size=\"" << num(0.62 * r) << " " << num(h + 0.0008)
        << "\" rgba=\"0.76 0.62 0.42 1\"" << kVisual << "/>\n";
    out << "      <geom type=\"cylinder\" size=\"" << num(0.52 * r) << " " << num(h + 0.0015)
        << "\" rgba=\"0.06 0.05 0.05 1\"" << kVisual << "/>\n";
  } else if (o.kind == kSponge) {
    const double w = sponge_width(o) / 2;
    out << g << "body\" type=\"box\" size=\"" << vec(o.size_m / 2, w, h) << "\" rgba=\"" << colour
        << "\" density=\"150\"/>\n";
    // The scouring layer on top, as on a kitchen sponge.
    out << "      <geom type=\"box\" size=\"" << vec(o.size_m / 2 - 0.001, w - 0.001, 0.003)
        << "\" pos=\"0 0 " << num(h - 0.0025) << "\" rgba=\"0.1 0.38 0.16 1\"" << kVisual << "/>\n";
  } else if (o.kind == kBin) {
    const double s = o.size_m / 2, t = kBinWall / 2;
    out << g << "bottom\" type=\"box\" size=\"" << vec(s, s, 0.003) << "\" pos=\"0 0 "
        << num(-h + 0.003) << "\" rgba=\"" << rgba(shade(o.rgb, 0.7)) << "\" density=\"1000\"/>\n";
    const double wall_x[4] = {s - t, -(s - t), 0, 0}, wall_y[4] = {0, 0, s - t, -(s - t)};
    for (int i = 0; i < 4; ++i) {
      const bool along_y = i < 2;
      out << g << "wall" << i << "\" type=\"box\" size=\""
          << vec(along_y ? t : s, along_y ? s : t, h - 0.002) << "\" pos=\""
          << vec(wall_x[i], wall_y[i], 0.002) << "\" rgba=\"" << colour
          << "\" density=\"1000\"/>\n";
    }
  } else if (o.kind == kBowl) {
    // A ring of wall segments on a round bottom. Walls stop 4 mm above the floor, so only the
    // bottom touches the table (fewer contacts, faster steps).
    const double r = o.size_m / 2, t = kBowlWall / 2;
    out << g << "bottom\" type=\"cylinder\" size=\"" << num(r - 0.01) << " 0.003\" pos=\"0 0 "
        << num(-h + 0.003) << "\" rgba=\"" << rgba(shade(o.rgb, 0.8)) << "\" density=\"800\"/>\n";
    const int segments = 16;
    const double half_len = (r - t) * std::tan(std::numbers::pi / segments) + 0.001;
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * std::numbers::pi * i / segments;
      out << g << "wall" << i << "\" type=\"box\" size=\"" << vec(t, half_len, h - 0.002)
          << "\" pos=\"" << vec((r - t) * std::cos(a), (r - t) * std::sin(a), 0.002)
          << "\" euler=\"0 0 " << num(a) << "\" rgba=\"" << colour << "\" density=\"800\"/>\n";
    }
  }
  out << "    </body>\n";
}

// The arm: links are visual (the expert plans around objects from above, and only the wrist
// and gripper touch the world), inertias explicit so the dynamics do not depend on the looks.
void arm(std::ostringstream& out) {
  const ArmSpec& a = arm_spec();
  auto joint = [&](int i, const char* axis) {
    out << "<joint name=\"" << a.names[i] << "\" axis=\"" << axis << "\" limited=\"true\" range=\""
        << num(a.lower[i]) << " " << num(a.upper[i]) << "\" damping=\"0.05\" armature=\"0.02\"/>\n";
  };
  const char* link = " material=\"arm\"";
  const char* dark = " material=\"arm_dark\"";
  out << "    <body name=\"arm_base\" pos=\"0 0 0\">\n";
  out << "      <geom type=\"cylinder\" size=\"0.07 " << num(a.base_height / 2) << "\" pos=\"0 0 "
      << num(a.base_height / 2) << "\"" << dark << kVisual << "/>\n";
  out << "      <body name=\"link1\" pos=\"0 0 " << num(a.base_height) << "\">\n        ";
  joint(0, "0 0 1");
  out << "        <inertial pos=\"0 0 0.03\" mass=\"0.6\" diaginertia=\"0.002 0.002 0.002\"/>\n";
  out << "        <geom type=\"cylinder\" size=\"0.05 "
      << num((a.shoulder_height - a.base_height) / 2) << "\" pos=\"0 0 "
      << num((a.shoulder_height - a.base_height) / 2) << "\"" << link << kVisual << "/>\n";
  out << "        <body name=\"link2\" pos=\"0 0 " << num(a.shoulder_height - a.base_height)
      << "\">\n          ";
  joint(1, "0 1 0");
  out << "          <inertial pos=\"0 0 " << num(a.upper_arm / 2)
      << "\" mass=\"0.5\" diaginertia=\"0.004 0.004 0.0005\"/>\n";
  out << "          <geom type=\"cylinder\" size=\"0.042 0.035\" zaxis=\"0 1 0\"" << dark << kVisual
      << "/>\n";
  out << "          <geom type=\"capsule\" fromto=\"0 0 0 0 0 " << num(a.upper_arm)
      << "\" size=\"0.03\"" << link << kVisual << "/>\n";
  out << "          <body name=\"link3\" pos=\"0 0 " << num(a.upper_arm) << "\">\n            ";
  joint(2, "0 1 0");
  out << "            <inertial pos=\"0 0 " << num(a.forearm_a / 2)
      << "\" mass=\"0.3\" diaginertia=\"0.001 0.001 0.0002\"/>\n";
  out << "            <geom type=\"cylinder\" size=\"0.035 0.032\" zaxis=\"0 1 0\"" << dark
      << kVisual << "/>\n";
  out << "            <geom type=\"capsule\" fromto=\"0 0 0 0 0 " << num(a.forearm_a)
      << "\" size=\"0.026\"" << link << kVisual << "/>\n";
  out << "            <body name=\"link4\" pos=\"0 0 " << num(a.forearm_a) << "\">\n              ";
  joint(3, "0 0 1");
  out << "              <inertial pos=\"0 0 " << num(a.forearm_b / 2)
      << "\" mass=\"0.25\" diaginertia=\"0.0008 0.0008 0.0001\"/>\n";
  out << "              <geom type=\"capsule\" fromto=\"0 0 0 0 0 " << num(a.forearm_b)
      << "\" size=\"0.022\"" << link << kVisual << "/>\n";
  out << "              <body name=\"link5\" pos=\"0 0 " << num(a.forearm_b)
      << "\">\n                ";
  joint(4, "0 1 0");
  out << "                <inertial pos=\"0 0 0.02\" mass=\"0.15\" diaginertia=\"0.0002 0.0002 "
         "0.0001\"/>\n";
  out << "                <geom type=\"cylinder\" size=\"0.026 0.026\" zaxis=\"0 1 0\"" << dark
      << kVisual << "/>\n";
  out << "                <geom name=\"" << kWristGeom << "\" type=\"capsule\" fromto=\"0 0 0 0 0 "
      << num(a.wrist) << "\" size=\"0.02\"" << link << "/>\n";
  out << "                <body name=\"link6\" pos=\"0 0 " << num(a.wrist)
      << "\">\n                  ";
  joint(5, "0 0 1");
  const double palm_z = 0.038, finger_base = 0.05;
  out << "                  <inertial pos=\"0 0 0.03\" mass=\"0.2\" diaginertia=\"0.0003 0.0003 "
         "0.0002\"/>\n";
  out << "                  <geom name=\"" << kPalmGeom
      << "\" type=\"box\" size=\"0.016 0.054 0.012\" pos=\"0 0 " << num(palm_z) << "\"" << dark
      << "/>\n";
  out << "                  <geom type=\"cylinder\" size=\"0.024 0.013\" pos=\"0 0 0.013\"" << link
      << kVisual << "/>\n";
  out << "                  <site name=\"" << kTcpSite << "\" pos=\"0 0 " << num(a.tcp)
      << "\" size=\"0.004\" rgba=\"1 0 0 0\"/>\n";
  out << "                  <camera name=\"" << kWristCamera
      << "\" pos=\"0.045 0 0.03\" xyaxes=\"0 1 0 1 0 0\" fovy=\"75\"/>\n";
  const double half = a.finger_length / 2;
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const char* name = side == 0 ? kFingerLeftJoint : kFingerRightJoint;
    const char* pad = side == 0 ? kFingerLeftGeom : kFingerRightGeom;
    out << "                  <body name=\"" << name << "_link\" pos=\"0 0 " << num(finger_base)
        << "\">\n";
    out << "                    <joint name=\"" << name << "\" type=\"slide\" axis=\"0 " << num(s)
        << " 0\" limited=\"true\" range=\"0 " << num(a.max_opening / 2)
        << "\" damping=\"3\" armature=\"0.002\"/>\n";
    out << "                    <inertial pos=\"0 0 0.03\" mass=\"0.03\" diaginertia=\"1e-5 1e-5 "
           "1e-5\"/>\n";
    out << "                    <geom name=\"" << pad << "\" type=\"box\" size=\"0.011 0.006 "
        << num(half) << "\" pos=\"0 " << num(s * 0.006) << " " << num(half)
        << "\" material=\"finger\" friction=\"1.5 0.02 0.001\" condim=\"4\"/>\n";
    out << "                  </body>\n";
  }
  out << "                </body>\n              </body>\n            </body>\n          </body>\n"
         "        </body>\n      </body>\n    </body>\n";
}

}  // namespace

std::string arm_motor_name(int joint) {
  return std::string("motor_") + arm_spec().names[static_cast<std::size_t>(joint)];
}

std::string tabletop_model_xml(const TabletopScene& scene, const TabletopModelOptions& options) {
  const Appearance& look = options.appearance;
  std::ostringstream out;
  out << R"(<mujoco model="tabletop">
  <compiler angle="radian"/>
  <option timestep=")"
      << num(options.timestep_s) << R"(" integrator="Euler" cone="elliptic" impratio="5"
          iterations="30" tolerance="1e-6" jacobian="sparse"/>
  <size njmax="600" nconmax="150"/>
  <statistic extent="1.5" center="0.25 0 0.1"/>
  <visual>
    <global offwidth=")"
      << options.offscreen_width << "\" offheight=\"" << options.offscreen_height << R"("/>
    <quality shadowsize="0" offsamples="0"/>
    <map znear="0.01" zfar="4"/>
    <headlight ambient=")"
      << vec(look.ambient, look.ambient, look.ambient)
      << R"(" diffuse="0.25 0.25 0.25" specular="0 0 0"/>
  </visual>
  <default>
    <geom friction="1 0.01 0.0005" solref="0.01 1"/>
  </default>
  <asset>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.85 0.87 0.9" rgb2="0.85 0.87 0.9"
             width="16" height="16"/>
    <texture name="grain" type="2d" builtin="checker" rgb1=")"
      << vec(look.table_rgb[0], look.table_rgb[1], look.table_rgb[2]) << "\" rgb2=\""
      << vec(look.table_rgb[0] * 0.93, look.table_rgb[1] * 0.93, look.table_rgb[2] * 0.93)
      << R"(" width="64" height="64"/>
    <material name="table" texture="grain" texrepeat="6 6" specular="0.1"/>
    <material name="floor" rgba="0.42 0.42 0.45 1"/>
    <material name="arm" rgba="0.92 0.92 0.9 1" specular="0.3"/>
    <material name="arm_dark" rgba="0.18 0.18 0.2 1" specular="0.3"/>
    <material name="finger" rgba="0.3 0.3 0.33 1"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" material="floor" contype="0" conaffinity="0"/>
)";
  const double cx = (kTableX0 + kTableX1) / 2, cy = (kTableY0 + kTableY1) / 2;
  const double hx = (kTableX1 - kTableX0) / 2, hy = (kTableY1 - kTableY0) / 2;
  // The top collides as a plane: box-box contacts between a large slab and small objects are
  // unreliable in MuJoCo (deep false penetrations); the slab under it is only for looks.
  out << "    <geom name=\"" << kTableGeom << "\" type=\"plane\" size=\"" << vec(hx, hy, 0.02)
      << "\" pos=\"" << vec(cx, cy, 0) << "\" material=\"table\"/>\n";
  out << "    <geom type=\"box\" size=\"" << vec(hx, hy, 0.02) << "\" pos=\""
      << vec(cx, cy, -0.0205) << "\" material=\"table\"" << kVisual << "/>\n";
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      out << "    <geom type=\"box\" size=\"0.025 0.025 0.365\" pos=\""
          << vec(cx + sx * (hx - 0.05), cy + sy * (hy - 0.05), -0.405)
          << "\" material=\"arm_dark\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  }
  out << "    <light name=\"key\" pos=\""
      << vec(look.light_pos[0], look.light_pos[1], look.light_pos[2]) << "\" dir=\""
      << vec(0.25 - look.light_pos[0], -look.light_pos[1], -look.light_pos[2]) << "\" diffuse=\""
      << vec(look.light_diffuse[0], look.light_diffuse[1], look.light_diffuse[2])
      << "\" specular=\"0.2 0.2 0.2\" castshadow=\"false\"/>\n";
  // Overhead: image up is +x (away from the base), image left is +y (the robot's left).
  out << "    <camera name=\"" << kOverheadCamera
      << "\" pos=\"0.3 0 1.05\" xyaxes=\"0 -1 0 1 0 0\" "
      << "fovy=\"" << num(options.fovy_deg) << "\"/>\n";
  // Front: facing the robot from beyond the table, looking down at the workspace.
  out << "    <camera name=\"" << kFrontCamera << "\" pos=\"1.0 0 0.5\" xyaxes=\""
      << look_at({1.0, 0.0, 0.5}, {0.28, 0.0, 0.04}) << "\" fovy=\"" << num(options.fovy_deg)
      << "\"/>\n";
  arm(out);
  for (const TabletopObject& o : scene.objects) object_body(out, o);
  out << "  </worldbody>\n  <actuator>\n";
  const double torque[kArmJoints] = {25, 45, 35, 12, 12, 6};
  for (int i = 0; i < kArmJoints; ++i) {
    out << "    <motor name=\"" << arm_motor_name(i) << "\" joint=\"" << arm_spec().names[i]
        << "\" ctrllimited=\"true\" ctrlrange=\"" << num(-torque[i]) << " " << num(torque[i])
        << "\"/>\n";
  }
  for (const char* finger : {kFingerLeftJoint, kFingerRightJoint}) {
    out << "    <position name=\"" << finger << "_servo\" joint=\"" << finger
        << "\" kp=\"400\" ctrllimited=\"true\" ctrlrange=\"0 " << num(arm_spec().max_opening / 2)
        << "\" forcelimited=\"true\" forcerange=\"-12 12\"/>\n";
  }
  out << "  </actuator>\n</mujoco>\n";
  return out.str();
}

}  // namespace vla::sim::tabletop
