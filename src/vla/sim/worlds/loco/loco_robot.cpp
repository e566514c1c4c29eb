#include "vla/sim/worlds/loco/loco_robot.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "vla/sim/worlds/loco/loco_mjcf.h"

namespace vla::sim::loco {
namespace {

constexpr double kHipX = 0.19, kHipY = 0.1;

using mjcf::num;

struct Leg {
  const char* name;
  double x, y;
};
constexpr Leg kLegs[] = {
    {"fl", kHipX, kHipY}, {"fr", kHipX, -kHipY}, {"hl", -kHipX, kHipY}, {"hr", -kHipX, -kHipY}};

void leg_xml(std::ostringstream& out, const Leg& leg) {
  const std::string n = leg.name;
  const double side = leg.y > 0 ? 1.0 : -1.0;
  out << "      <body name=\"" << n << "_hip\" pos=\"" << num(leg.x) << " " << num(leg.y)
      << " 0\">\n"
      << "        <joint name=\"" << n
      << "_hip_abd\" class=\"leg\" axis=\"1 0 0\" range=\"-0.5 0.5\"/>\n"
      << "        <geom class=\"robot\" type=\"sphere\" size=\"0.03\" mass=\"0.3\"/>\n"
      << "        <body name=\"" << n << "_thigh\" pos=\"0 " << num(side * 0.05) << " 0\">\n"
      << "          <joint name=\"" << n
      << "_hip_pitch\" class=\"leg\" axis=\"0 1 0\" range=\"-1.0 2.0\"/>\n"
      << "          <geom class=\"robot\" type=\"capsule\" size=\"0.022\" fromto=\"0 0 0 0 0 "
      << num(-kThighM) << "\" mass=\"0.6\"/>\n"
      << "          <body name=\"" << n << "_shank\" pos=\"0 0 " << num(-kThighM) << "\">\n"
      << "            <joint name=\"" << n
      << "_knee\" class=\"leg\" axis=\"0 1 0\" range=\"-2.6 -0.3\"/>\n"
      << "            <geom class=\"robot\" type=\"capsule\" size=\"0.017\" fromto=\"0 0 0 0 0 "
      << num(-kShankM + kFootM) << "\" mass=\"0.3\"/>\n"
      << "            <geom name=\"" << n << "_foot\" class=\"foot\" type=\"sphere\" size=\""
      << num(kFootM) << "\" pos=\"0 0 " << num(-kShankM) << "\" mass=\"0.05\"/>\n"
      << "          </body>\n        </body>\n      </body>\n";
}

// One arm hanging from the shoulder: pitch (forward/back), roll (out to the side), elbow, then a
// palm with two fingers that close towards each other (one actuator, the second finger coupled).
void arm_xml(std::ostringstream& out, const std::string& s, double side) {
  const std::string roll = side > 0 ? "-0.2 1.6" : "-1.6 0.2";
  out << "          <body name=\"" << s << "_shoulder\" pos=\"0 " << num(side * 0.14)
      << " 0.26\">\n"
      << "            <joint name=\"" << s
      << "_shoulder_pitch\" class=\"upper\" axis=\"0 1 0\" range=\"-3.0 1.2\"/>\n"
      << "            <joint name=\"" << s
      << "_shoulder_roll\" class=\"upper\" axis=\"1 0 0\" range=\"" << roll << "\"/>\n"
      << "            <geom class=\"robot\" type=\"capsule\" size=\"0.03\" fromto=\"0 0 0 0 0 "
         "-0.2\" mass=\"0.4\"/>\n"
      << "            <body name=\"" << s << "_forearm\" pos=\"0 0 -0.2\">\n"
      << "              <joint name=\"" << s
      << "_elbow\" class=\"upper\" axis=\"0 1 0\" range=\"-2.4 0.1\"/>\n"
      << "              <geom class=\"robot\" type=\"capsule\" size=\"0.025\" fromto=\"0 0 0 0 0 "
         "-0.18\" mass=\"0.3\"/>\n"
      << "              <body name=\"" << s << "_hand\" pos=\"0 0 -0.2\">\n"
      << "                <geom name=\"" << s
      << "_palm\" class=\"robot\" type=\"box\" size=\"0.03 0.05 0.012\" mass=\"0.2\"/>\n"
      << "                <site name=\"" << s << "_grip\" pos=\"0 0 -0.05\" size=\"0.01\"/>\n";
  for (int f = 0; f < 2; ++f) {
    const double dir = f == 0 ? 1.0 : -1.0;
    out << "                <body name=\"" << s << "_finger" << f << "\" pos=\"0 "
        << num(dir * 0.008) << " -0.05\">\n"
        << "                  <joint name=\"" << s << "_finger" << f
        << "\" type=\"slide\" axis=\"0 " << num(dir) << " 0\" range=\"0 " << num(kFingerOpenM)
        << "\" damping=\"2\" armature=\"0.01\"/>\n"
        << "                  <geom class=\"finger\" type=\"box\" size=\"0.025 0.006 0.04\" "
           "mass=\"0.05\"/>\n"
        << "                </body>\n";
  }
  out << "              </body>\n            </body>\n          </body>\n";
}

}  // namespace

const std::vector<std::string>& leg_joint_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Leg& leg : kLegs) {
      for (const char* j : {"_hip_abd", "_hip_pitch", "_knee"})
        n.push_back(leg.name + std::string(j));
    }
    return n;
  }();
  return names;
}

const std::vector<std::string>& upper_joint_names() {
  static const std::vector<std::string> names = {
      "waist_yaw", "waist_pitch",      "l_shoulder_pitch", "l_shoulder_roll",
      "l_elbow",   "r_shoulder_pitch", "r_shoulder_roll",  "r_elbow"};
  return names;
}

const std::array<double, kLegJoints>& default_leg_pose() {
  // Hip pitch 0.55 and knee -1.1 put each foot under its hip: 2 × 0.2 m × cos(0.55) + the foot.
  static const std::array<double, kLegJoints> pose = {0, 0.55, -1.1, 0, 0.55, -1.1,
                                                      0, 0.55, -1.1, 0, 0.55, -1.1};
  return pose;
}

const std::array<double, kUpperJoints>& default_upper_pose() {
  static const std::array<double, kUpperJoints> pose = {0, 0, 0, 0.15, -0.3, 0, -0.15, -0.3};
  return pose;
}

const std::array<std::array<double, 2>, kLegJoints>& leg_joint_ranges() {
  static const std::array<std::array<double, 2>, kLegJoints> r = [] {
    std::array<std::array<double, 2>, kLegJoints> out{};
    for (int leg = 0; leg < 4; ++leg) {
      out[3 * leg] = {-0.5, 0.5};
      out[3 * leg + 1] = {-1.0, 2.0};
      out[3 * leg + 2] = {-2.6, -0.3};
    }
    return out;
  }();
  return r;
}

const std::array<std::array<double, 2>, kUpperJoints>& upper_joint_ranges() {
  static const std::array<std::array<double, 2>, kUpperJoints> r = {{{-1.6, 1.6},
                                                                     {-0.4, 1.0},
                                                                     {-3.0, 1.2},
                                                                     {-0.2, 1.6},
                                                                     {-2.4, 0.1},
                                                                     {-3.0, 1.2},
                                                                     {-1.6, 0.2},
                                                                     {-2.4, 0.1}}};
  return r;
}

RobotXml robot_xml(double x, double y, double yaw_rad) {
  RobotXml xml;
  // Robot geoms collide with the floor and the props (conaffinity 1) but not with each other
  // (contype 2 meets no robot conaffinity): the legs cross the base's outline when they swing.
  xml.defaults =
      "    <default class=\"robot\"><geom contype=\"2\" conaffinity=\"1\" rgba=\"0.35 0.38 0.42 "
      "1\" "
      "friction=\"0.8 0.01 0.001\"/></default>\n"
      "    <default class=\"foot\"><geom contype=\"2\" conaffinity=\"1\" rgba=\"0.1 0.1 0.1 1\" "
      "friction=\"1.0 0.02 0.001\" condim=\"3\"/></default>\n"
      "    <default class=\"finger\"><geom contype=\"2\" conaffinity=\"1\" rgba=\"0.2 0.2 0.25 1\" "
      "friction=\"1.5 0.02 0.002\" condim=\"4\"/></default>\n"
      "    <default class=\"leg\"><joint damping=\"0.8\" armature=\"0.01\"/></default>\n"
      "    <default class=\"upper\"><joint damping=\"1.5\" armature=\"0.01\"/></default>\n";
  std::ostringstream b;
  b << "    <body name=\"base\" pos=\"" << num(x) << " " << num(y) << " "
    << num(kStandHeightM + 0.01) << "\" quat=\"" << num(std::cos(yaw_rad / 2)) << " 0 0 "
    << num(std::sin(yaw_rad / 2)) << "\">\n"
    << "      <freejoint name=\"base_free\"/>\n"
    << "      <geom name=\"base_body\" class=\"robot\" type=\"box\" size=\"0.24 0.13 0.055\" "
       "mass=\"7\"/>\n"
    << "      <site name=\"imu\" pos=\"0 0 0\" size=\"0.01\"/>\n";
  for (const Leg& leg : kLegs) leg_xml(b, leg);
  b << "      <body name=\"waist\" pos=\"0.1 0 0.055\">\n"
    << "        <joint name=\"waist_yaw\" class=\"upper\" axis=\"0 0 1\" range=\"-1.6 1.6\"/>\n"
    << "        <geom class=\"robot\" type=\"cylinder\" size=\"0.06 0.02\" pos=\"0 0 0.02\" "
       "mass=\"0.5\"/>\n"
    << "        <body name=\"torso\" pos=\"0 0 0.04\">\n"
    << "          <joint name=\"waist_pitch\" class=\"upper\" axis=\"0 1 0\" range=\"-0.4 1.0\"/>\n"
    << "          <geom name=\"torso_body\" class=\"robot\" type=\"capsule\" size=\"0.05\" "
       "fromto=\"0 0 0 0 0 0.24\" mass=\"1.8\"/>\n"
    << "          <geom class=\"robot\" type=\"box\" size=\"0.05 0.15 0.03\" pos=\"0 0 0.26\" "
       "mass=\"0.4\"/>\n"
    << "          <geom name=\"head\" class=\"robot\" type=\"sphere\" size=\"0.055\" pos=\"0 0 "
       "0.35\" mass=\"0.3\" rgba=\"0.85 0.85 0.8 1\"/>\n"
    // Forward and 30° down: the floor a metre ahead and the hands both in view.
    << "          <camera name=\"head\" pos=\"0.06 0 0.36\" xyaxes=\"0 -1 0 0.5 0 0.866\" "
       "fovy=\"75\"/>\n";
  arm_xml(b, "l", 1.0);
  arm_xml(b, "r", -1.0);
  b << "        </body>\n      </body>\n    </body>\n";
  xml.body = b.str();

  std::ostringstream a;
  const auto& legs = leg_joint_names();
  const auto& leg_r = leg_joint_ranges();
  for (int i = 0; i < kLegJoints; ++i) {
    a << "    <position name=\"" << legs[i] << "\" joint=\"" << legs[i]
      << "\" kp=\"45\" ctrlrange=\"" << num(leg_r[i][0]) << " " << num(leg_r[i][1])
      << "\" forcerange=\"-28 28\" forcelimited=\"true\" ctrllimited=\"true\"/>\n";
  }
  const auto& upper = upper_joint_names();
  const auto& up_r = upper_joint_ranges();
  for (int i = 0; i < kUpperJoints; ++i) {
    a << "    <position name=\"" << upper[i] << "\" joint=\"" << upper[i]
      << "\" kp=\"30\" ctrlrange=\"" << num(up_r[i][0]) << " " << num(up_r[i][1])
      << "\" forcerange=\"-15 15\" forcelimited=\"true\" ctrllimited=\"true\"/>\n";
  }
  for (const char* s : {"l", "r"}) {
    a << "    <position name=\"" << s << "_gripper\" joint=\"" << s << "_finger0\" kp=\"200\" "
      << "ctrlrange=\"0 " << num(kFingerOpenM)
      << "\" forcerange=\"-20 20\" forcelimited=\"true\" ctrllimited=\"true\"/>\n";
  }
  xml.actuators = a.str();
  std::ostringstream e;
  for (const char* s : {"l", "r"}) {
    e << "    <joint joint1=\"" << s << "_finger1\" joint2=\"" << s << "_finger0\" "
      << "polycoef=\"0 1 0 0 0\"/>\n";
  }
  xml.equality = e.str();
  return xml;
}

}  // namespace vla::sim::loco
