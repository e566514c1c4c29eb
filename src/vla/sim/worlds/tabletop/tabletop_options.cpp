#include "vla/sim/worlds/tabletop/tabletop_options.h"

#include <algorithm>

#include "vla/sim/env_settings.h"
#include "vla/sim/worlds/tabletop/tabletop_model.h"

namespace vla::sim::tabletop {

TabletopConfig tabletop_config(const EnvOptions& o) {
  TabletopConfig c;
  if (o.image_width > 0) c.image_width = o.image_width;
  if (o.image_height > 0) c.image_height = o.image_height;
  c.render = o.render;
  c.speech_bank = o.speech_bank;
  c.wrist_camera = std::find(o.extra_cameras.begin(), o.extra_cameras.end(), kWristCamera) !=
                   o.extra_cameras.end();
  if (o.control_hz > 0) c.control_hz = o.control_hz;
  if (o.physics_hz > 0) c.physics_hz = o.physics_hz;
  // max_steps is applied after the settings: it is a budget in control steps at the final rate.
  apply_env_settings("tabletop", o.settings,
                     {{"bell_episode_s", &c.bell_episode_s, nullptr},
                      {"max_episode_s", &c.max_episode_s, nullptr},
                      {"graspables", nullptr, &c.graspables},
                      {"privileged_state", nullptr, &c.privileged_state}});
  if (o.max_steps > 0) c.max_episode_s = o.max_steps / c.control_hz;
  return c;
}

}  // namespace vla::sim::tabletop
