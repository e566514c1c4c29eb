#include "vla/sim/smoke_scene.h"

#include <algorithm>
#include <string>

namespace vla::sim {

std::string smoke_scene_xml(int max_width, int max_height) {
  const std::string offwidth = std::to_string(std::max(max_width, 64));
  const std::string offheight = std::to_string(std::max(max_height, 64));
  return R"(<mujoco model="smoke">
  <visual>
    <global offwidth=")" +
         offwidth + R"(" offheight=")" + offheight + R"("/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4"/>
  </visual>
  <asset>
    <texture name="checker" type="2d" builtin="checker" rgb1="0.85 0.85 0.85"
             rgb2="0.25 0.25 0.3" width="256" height="256"/>
    <material name="floor" texture="checker" texrepeat="6 6" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor"/>
    <geom name="red_box" type="box" pos="-0.6 0.3 0.2" size="0.2 0.2 0.2" rgba="0.9 0.15 0.1 1"/>
    <geom name="green_ball" type="sphere" pos="0.1 -0.2 0.25" size="0.25" rgba="0.1 0.8 0.2 1"/>
    <geom name="blue_cylinder" type="cylinder" pos="0.7 0.4 0.3" size="0.15 0.3"
          rgba="0.15 0.3 0.95 1"/>
    <camera name="main" pos="0 -2.6 1.4" xyaxes="1 0 0 0 0.5 0.87" fovy="50"/>
  </worldbody>
</mujoco>
)";
}

}  // namespace vla::sim
