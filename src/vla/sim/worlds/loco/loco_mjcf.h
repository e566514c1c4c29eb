// Number formatting for the loco world's MJCF writers (loco_robot.cpp, loco_model.cpp).
#pragma once

#include <cstdio>
#include <string>

namespace vla::sim::loco::mjcf {

inline std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}
inline std::string vec(double a, double b, double c) {
  return num(a) + " " + num(b) + " " + num(c);
}

}  // namespace vla::sim::loco::mjcf
