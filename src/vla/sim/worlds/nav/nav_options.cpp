#include "vla/sim/worlds/nav/nav_options.h"

#include <algorithm>

#include "vla/sim/env_settings.h"

namespace vla::sim::nav {

NavConfig nav_config(const EnvOptions& o) {
  NavConfig c;
  if (o.image_width > 0) c.image_width = o.image_width;
  if (o.image_height > 0) c.image_height = o.image_height;
  c.render = o.render;
  c.render_depth = std::find(o.extra_cameras.begin(), o.extra_cameras.end(), "front_depth") !=
                   o.extra_cameras.end();
  if (o.control_hz > 0) c.control_hz = o.control_hz;
  if (o.physics_hz > 0) c.physics_hz = o.physics_hz;
  if (o.max_steps > 0) c.max_twist_steps = o.max_steps;
  apply_env_settings("nav", o.settings,
                     {{"max_command_steps", nullptr, &c.max_command_steps},
                      {"stop_radius_m", &c.stop_radius_m, nullptr}});
  return c;
}

}  // namespace vla::sim::nav
