// The tabletop MJCF's contact behaviour: upright cylinders stand still on cubes and on the bin
// floor (MuJoCo 2.2 gives a bare cylinder on a box one rocking contact; tabletop_model.cpp).
// With bare cylinders (no feet) the tape roll here slid 2.2 cm across the bin floor.
#include "vla/sim/worlds/tabletop/tabletop_model.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>
#include <vector>

#include "vla/sim/model.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"
#include "vla/sim/worlds/tabletop/tabletop_success.h"

namespace vla::sim::tabletop {
namespace {

TabletopObject make(const std::string& name, const std::string& kind, double size, double height,
                    double x, double y, double z) {
  TabletopObject o;
  o.name = name;
  o.kind = kind;
  o.color = "red";
  o.size_m = size;
  o.height_m = height;
  o.position = {x, y, z};
  return o;
}

ObjectState state_of(const mjModel* m, const mjData* d, const TabletopObject& o) {
  ObjectState s;
  s.spec = &o;
  const int b = mj_name2id(m, mjOBJ_BODY, o.name.c_str());
  for (int k = 0; k < 3; ++k) s.pos[static_cast<std::size_t>(k)] = d->xpos[3 * b + k];
  for (int k = 0; k < 9; ++k) s.mat[static_cast<std::size_t>(k)] = d->xmat[9 * b + k];
  s.start = o.position;
  return s;
}

// Cylinders set (slightly off-centre, 1 mm above) on cubes, and a tape roll dropped into the bin,
// then 2 s of physics with the arm held at its start pose, far from them.
TEST(TabletopModel, CylindersStandStillOnCubesAndOnTheBinFloor) {
  TabletopScene scene;
  const double cubes[3][2] = {{0.03, 0.033}, {0.044, 0.047}, {0.05, 0.05}};  // cube, cylinder
  for (int i = 0; i < 3; ++i) {
    const double y = 0.25 + 0.08 * i, cube = cubes[i][0], cyl = cubes[i][1] / 1.1;
    scene.objects.push_back(make("cube_" + std::to_string(i), kCube, cube, cube, 0.3, y, cube / 2));
    scene.objects.push_back(make("cylinder_" + std::to_string(i), kCylinder, cyl, 0.065,
                                 0.3 + 0.003, y - 0.002, cube + 0.001 + 0.0325));
  }
  scene.objects.push_back(make("bin", kBin, kBinOuter, kBinHeight, 0.3, -0.3, kBinHeight / 2));
  scene.objects.push_back(make("tape", kTape, 0.06, 0.026, 0.31, -0.29, 0.006 + 0.013 + 0.03));
  const auto model = Model::from_xml(tabletop_model_xml(scene, TabletopModelOptions{}));
  Data data(model);
  const mjModel* m = model->get();
  mjData* d = data.get();
  // Released as the gripper lets go: rocking a little (0.5 rad/s about a horizontal axis).
  for (int i = 0; i < 3; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, ("cylinder_" + std::to_string(i) + "_free").c_str());
    d->qvel[m->jnt_dofadr[j] + 3] = 0.5;
  }
  mj_forward(m, d);
  // The arm (upright at qpos 0, far above the objects) is held there kinematically.
  std::vector<int> arm_joints;
  for (const char* name : arm_spec().names) arm_joints.push_back(mj_name2id(m, mjOBJ_JOINT, name));
  const int steps = static_cast<int>(2.0 / m->opt.timestep);
  for (int t = 0; t < steps; ++t) {
    for (int j : arm_joints) {
      d->qpos[m->jnt_qposadr[j]] = 0;
      d->qvel[m->jnt_dofadr[j]] = 0;
    }
    mj_step(m, d);
  }
  for (int i = 0; i < 3; ++i) {
    const TabletopObject& cube = scene.objects[static_cast<std::size_t>(2 * i)];
    const TabletopObject& cyl = scene.objects[static_cast<std::size_t>(2 * i + 1)];
    const ObjectState top = state_of(m, d, cyl), base = state_of(m, d, cube);
    EXPECT_TRUE(is_stacked(top, base))
        << cyl.name << " at " << top.pos[0] << " " << top.pos[1] << " " << top.pos[2];
    EXPECT_GT(top.mat[8], 0.99) << cyl.name << " tilted";
    EXPECT_LT(std::hypot(top.pos[0] - cyl.position[0], top.pos[1] - cyl.position[1]), 0.005)
        << cyl.name << " slid";
  }
  const ObjectState tape = state_of(m, d, scene.objects[7]);
  const ObjectState bin = state_of(m, d, scene.objects[6]);
  EXPECT_TRUE(is_inside(tape, bin)) << tape.pos[0] << " " << tape.pos[1] << " " << tape.pos[2];
  EXPECT_GT(tape.mat[8], 0.99);
  EXPECT_LT(std::hypot(tape.pos[0] - 0.31, tape.pos[1] + 0.29), 0.005);
}

}  // namespace
}  // namespace vla::sim::tabletop
