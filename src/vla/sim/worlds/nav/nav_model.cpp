#include "vla/sim/worlds/nav/nav_model.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>

#include "vla/sim/worlds/nav/nav_layout.h"

namespace vla::sim::nav {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}
std::string vec(double a, double b, double c) {
  return num(a) + " " + num(b) + " " + num(c);
}

// A geom line. `solid` geoms collide with the robot; decorations never touch anything.
void geom(std::ostringstream& out, const std::string& attrs, bool solid) {
  out << "      <geom " << attrs;
  if (!solid) out << " contype=\"0\" conaffinity=\"0\" group=\"1\"";
  out << "/>\n";
}

std::string box(const std::string& name, double hx, double hy, double hz, double x, double y,
                double z, const std::string& look) {
  std::string s = name.empty() ? "" : "name=\"" + name + "\" ";
  return s + "type=\"box\" size=\"" + vec(hx, hy, hz) + "\" pos=\"" + vec(x, y, z) + "\" " + look;
}

void bed(std::ostringstream& out, const std::string& n) {
  geom(out, box(n + "_base", 1.0, 0.45, 0.17, 0, 0, 0.25, "material=\"metal\""), true);
  geom(out, box(n + "_mattress", 0.97, 0.44, 0.07, 0, 0, 0.49, "material=\"linen\""), false);
  geom(out, box(n + "_blanket", 0.6, 0.46, 0.075, -0.36, 0, 0.5, "material=\"blanket\""), false);
  geom(out, box(n + "_pillow", 0.14, 0.3, 0.05, 0.78, 0, 0.6, "material=\"linen\""), false);
  geom(out, box(n + "_head", 0.03, 0.47, 0.36, 0.99, 0, 0.46, "material=\"metal\""), true);
  geom(out, box(n + "_foot", 0.03, 0.47, 0.25, -0.99, 0, 0.35, "material=\"metal\""), true);
}

void cabinet(std::ostringstream& out, const std::string& n) {
  geom(out, box(n + "_body", 0.3, 0.23, 0.45, 0, 0, 0.45, "material=\"wood\""), true);
  for (double z : {0.25, 0.55}) {
    geom(out, box("", 0.27, 0.006, 0.12, 0, 0.232, z, "material=\"wood_light\""), false);
    geom(out, box("", 0.06, 0.012, 0.012, 0, 0.245, z + 0.07, "rgba=\"0.15 0.15 0.15 1\""), false);
  }
}

void chair(std::ostringstream& out, const std::string& n) {
  geom(out, box(n + "_seat", 0.22, 0.22, 0.03, 0, 0, 0.45, "material=\"upholstery\""), true);
  geom(out, box(n + "_back", 0.22, 0.03, 0.22, 0, -0.2, 0.72, "material=\"upholstery\""), true);
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      geom(out,
           "type=\"cylinder\" size=\"0.018 0.21\" pos=\"" + vec(sx * 0.19, sy * 0.19, 0.21) +
               "\" material=\"metal\"",
           true);
    }
  }
}

void table(std::ostringstream& out, const std::string& n) {
  geom(out, box(n + "_body", 0.22, 0.2, 0.27, 0, 0, 0.29, "material=\"wood_light\""), true);
  geom(out, box(n + "_top", 0.25, 0.22, 0.02, 0, 0, 0.58, "material=\"wood\""), false);
  geom(out, box("", 0.18, 0.006, 0.08, 0, 0.203, 0.42, "material=\"wood\""), false);
}

void ball(std::ostringstream& out) {
  const double r = 0.11;
  geom(out,
       "name=\"ball_shell\" type=\"sphere\" size=\"0.11\" pos=\"0 0 0.11\" material=\"ball_white\"",
       true);
  // Twelve black patches at the vertices of an icosahedron, as on a classic football.
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  const double vertices[12][3] = {{0, 1, phi}, {0, -1, phi}, {0, 1, -phi}, {0, -1, -phi},
                                  {1, phi, 0}, {-1, phi, 0}, {1, -phi, 0}, {-1, -phi, 0},
                                  {phi, 0, 1}, {-phi, 0, 1}, {phi, 0, -1}, {-phi, 0, -1}};
  for (const auto& v : vertices) {
    const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double nx = v[0] / norm, ny = v[1] / norm, nz = v[2] / norm;
    const double c = r - 0.007;
    geom(out,
         "type=\"ellipsoid\" size=\"0.043 0.043 0.0125\" pos=\"" +
             vec(nx * c, ny * c, 0.11 + nz * c) + "\" zaxis=\"" + vec(nx, ny, nz) +
             "\" material=\"ball_black\"",
         false);
  }
}

void medkit(std::ostringstream& out) {
  geom(out, box("medkit_case", 0.2, 0.09, 0.14, 0, 0, 0.14, "material=\"medkit_white\""), true);
  // A red cross on every visible face, so the kit reads as one from any side.
  for (double s : {-1.0, 1.0}) {
    geom(out, box("", 0.03, 0.004, 0.095, 0, s * 0.091, 0.14, "material=\"medkit_red\""), false);
    geom(out, box("", 0.095, 0.004, 0.03, 0, s * 0.091, 0.14, "material=\"medkit_red\""), false);
    geom(out, box("", 0.004, 0.02, 0.065, s * 0.201, 0, 0.14, "material=\"medkit_red\""), false);
    geom(out, box("", 0.004, 0.065, 0.02, s * 0.201, 0, 0.14, "material=\"medkit_red\""), false);
  }
  geom(out, box("", 0.028, 0.075, 0.003, 0, 0, 0.281, "material=\"medkit_red\""), false);
  geom(out, box("", 0.075, 0.028, 0.003, 0, 0, 0.281, "material=\"medkit_red\""), false);
  geom(out, box("", 0.07, 0.012, 0.012, 0, 0, 0.295, "rgba=\"0.25 0.25 0.25 1\""), false);
}

void trash_bin(std::ostringstream& out) {
  geom(out,
       "name=\"trash_bin_body\" type=\"cylinder\" size=\"0.2 0.27\" pos=\"0 0 0.27\" "
       "material=\"bin\"",
       true);
  geom(out, "type=\"cylinder\" size=\"0.212 0.022\" pos=\"0 0 0.55\" material=\"bin_rim\"", false);
  geom(out, "type=\"cylinder\" size=\"0.186 0.004\" pos=\"0 0 0.5725\" rgba=\"0.05 0.05 0.05 1\"",
       false);
  geom(out, "type=\"cylinder\" size=\"0.2015 0.035\" pos=\"0 0 0.36\" material=\"bin_band\"",
       false);
  geom(out, box("", 0.03, 0.06, 0.012, 0.215, 0, 0.03, "material=\"bin_rim\""), false);
}

void robot(std::ostringstream& out, double fovy_deg) {
  out << R"(    <body name="robot" pos="0 0 0">
      <joint name="root_x" type="slide" axis="1 0 0"/>
      <joint name="root_y" type="slide" axis="0 1 0"/>
      <joint name="root_yaw" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0.12" mass="8" diaginertia="0.1 0.1 0.16"/>
)";
  geom(out,
       "name=\"robot_chassis\" type=\"cylinder\" size=\"0.2 0.09\" pos=\"0 0 0.12\" "
       "material=\"robot_body\"",
       true);
  geom(out, "type=\"cylinder\" size=\"0.19 0.008\" pos=\"0 0 0.218\" material=\"robot_top\"",
       false);
  for (double s : {-1.0, 1.0}) {
    geom(out,
         "type=\"cylinder\" size=\"0.06 0.018\" pos=\"" + vec(0, s * 0.2, 0.06) +
             "\" zaxis=\"0 1 0\" rgba=\"0.05 0.05 0.05 1\"",
         false);
  }
  geom(out, box("", 0.02, 0.02, 0.06, 0.15, 0, 0.28, "material=\"robot_body\""), false);
  geom(out, box("", 0.022, 0.05, 0.02, 0.17, 0, 0.35, "rgba=\"0.1 0.1 0.12 1\""), false);
  const double pitch = 10.0 * std::numbers::pi / 180.0;  // the front camera looks slightly down
  out << "      <camera name=\"front\" pos=\"0.195 0 0.35\" xyaxes=\"0 -1 0 "
      << vec(std::sin(pitch), 0, std::cos(pitch)) << "\" fovy=\"" << num(fovy_deg) << "\"/>\n";
  const double chase = 35.0 * std::numbers::pi / 180.0;
  out << "      <camera name=\"chase\" pos=\"-1.5 0 1.5\" xyaxes=\"0 -1 0 "
      << vec(std::sin(chase), 0, std::cos(chase)) << "\" fovy=\"60\"/>\n";
  out << "    </body>\n";
}

}  // namespace

std::string nav_model_xml(const NavModelOptions& options) {
  const Layout& layout = ward_layout();
  std::ostringstream out;
  out << R"(<mujoco model="nav_ward">
  <compiler angle="radian"/>
  <option timestep=")"
      << num(options.timestep_s) << R"(" integrator="Euler"/>
  <statistic extent="10" center="0 0 1"/>
  <visual>
    <global offwidth=")"
      << options.offscreen_width << "\" offheight=\"" << options.offscreen_height << R"("/>
    <quality shadowsize="1024" offsamples="0"/>
    <map znear="0.002" zfar="3"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.2 0.2 0.2" specular="0 0 0"/>
  </visual>
  <asset>
    <texture name="tiles" type="2d" builtin="checker" rgb1="0.8 0.8 0.78" rgb2="0.66 0.68 0.7"
             width="256" height="256"/>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.92 0.92 0.9" rgb2="0.92 0.92 0.9"
             width="16" height="16"/>
    <material name="floor" texture="tiles" texrepeat="3 3" texuniform="true"/>
    <material name="wall" rgba="0.78 0.86 0.82 1"/>
    <material name="metal" rgba="0.72 0.74 0.78 1" specular="0.6" shininess="0.6"/>
    <material name="linen" rgba="0.93 0.95 0.97 1"/>
    <material name="blanket" rgba="0.45 0.65 0.85 1"/>
    <material name="wood" rgba="0.62 0.46 0.3 1"/>
    <material name="wood_light" rgba="0.8 0.7 0.55 1"/>
    <material name="upholstery" rgba="0.22 0.36 0.6 1"/>
    <material name="ball_white" rgba="0.97 0.97 0.97 1" specular="0.3"/>
    <material name="ball_black" rgba="0.04 0.04 0.04 1"/>
    <material name="medkit_white" rgba="0.96 0.96 0.95 1" specular="0.3"/>
    <material name="medkit_red" rgba="0.85 0.05 0.05 1"/>
    <material name="bin" rgba="0.3 0.45 0.38 1"/>
    <material name="bin_rim" rgba="0.18 0.2 0.2 1"/>
    <material name="bin_band" rgba="0.85 0.85 0.8 1"/>
    <material name="robot_body" rgba="0.2 0.22 0.25 1"/>
    <material name="robot_top" rgba="0.85 0.55 0.1 1"/>
  </asset>
  <worldbody>
)";
  out << "    <geom name=\"floor\" type=\"plane\" size=\""
      << vec(layout.outer.hx + 1, layout.outer.hy + 1, 0.1)
      << "\" material=\"floor\" contype=\"0\" conaffinity=\"0\"/>\n";
  for (std::size_t i = 0; i < layout.walls.size(); ++i) {
    const Rect& w = layout.walls[i];
    out << "    <geom name=\"wall_" << i << "\" type=\"box\" size=\""
        << vec(w.hx, w.hy, layout.wall_height / 2) << "\" pos=\""
        << vec(w.cx, w.cy, layout.wall_height / 2) << "\" material=\"wall\"/>\n";
  }
  for (const Room& room : layout.rooms) {
    out << "    <light name=\"light_" << room.name << "\" pos=\""
        << vec(room.bounds.cx, room.bounds.cy, layout.wall_height - 0.2)
        << "\" dir=\"0 0 -1\" cutoff=\"85\" exponent=\"1\" diffuse=\"0.45 0.45 0.45\" "
           "specular=\"0.1 0.1 0.1\" castshadow=\"false\"/>\n";
  }
  out << "    <light name=\"light_corridor\" pos=\"0 0 2.6\" dir=\"0 0 -1\" cutoff=\"85\" "
         "exponent=\"1\" diffuse=\"0.4 0.4 0.4\" specular=\"0 0 0\" castshadow=\"false\"/>\n";
  robot(out, options.fovy_deg);
  for (const FurnitureSpec& f : furniture_pool()) {
    out << "    <body name=\"" << f.name << "\" mocap=\"true\" pos=\"0 0 " << num(kHiddenZ)
        << "\">\n";
    switch (f.kind) {
      case FurnitureKind::kBed:
        bed(out, f.name);
        break;
      case FurnitureKind::kCabinet:
        cabinet(out, f.name);
        break;
      case FurnitureKind::kChair:
        chair(out, f.name);
        break;
      case FurnitureKind::kTable:
        table(out, f.name);
        break;
    }
    out << "    </body>\n";
  }
  for (const TargetSpec& t : target_specs()) {
    out << "    <body name=\"" << t.name << "\" mocap=\"true\" pos=\"0 0 " << num(kHiddenZ)
        << "\">\n";
    if (t.name == "ball") ball(out);
    if (t.name == "medkit") medkit(out);
    if (t.name == "trash_bin") trash_bin(out);
    out << "    </body>\n";
  }
  out << R"(  </worldbody>
  <actuator>
    <velocity name="drive_x" joint="root_x" kv="300" forcelimited="true" forcerange="-400 400"/>
    <velocity name="drive_y" joint="root_y" kv="300" forcelimited="true" forcerange="-400 400"/>
    <velocity name="drive_yaw" joint="root_yaw" kv="20" forcelimited="true" forcerange="-60 60"/>
  </actuator>
</mujoco>
)";
  return out.str();
}

}  // namespace vla::sim::nav
