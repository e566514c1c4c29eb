#include "vla/sim/worlds/tabletop/tabletop_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/sim/registry.h"
#include "vla/sim/worlds/tabletop/tabletop_expert.h"
#include "vla/sim/worlds/tabletop/tabletop_layout.h"

namespace vla::sim::tabletop {
namespace {

TabletopConfig small_config(bool render = true) {
  TabletopConfig c;
  c.image_width = 48;
  c.image_height = 48;
  c.render = render;
  return c;
}

TaskSpec family(const std::string& name) {
  TaskSpec t;
  t.target = name;
  t.action_interface = ActionInterface::kJointPosition;
  return t;
}

TEST(TabletopScene, SampledScenesAreDeterministicReachableAndApart) {
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const TabletopScene a = sample_scene(seed), b = sample_scene(seed);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (const char* name : {"bin", "bowl", "tape", "sponge", "cube_0", "cube_1", "cylinder_0"}) {
      EXPECT_GE(a.index_of(name), 0) << name << " seed " << seed;
    }
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
      const TabletopObject& o = a.objects[i];
      EXPECT_EQ(o.position, b.objects[i].position);
      EXPECT_TRUE(reach_region().contains(o.position[0], o.position[1])) << o.name;
      for (std::size_t j = 0; j < i; ++j) {
        const TabletopObject& p = a.objects[j];
        EXPECT_GT(std::hypot(o.position[0] - p.position[0], o.position[1] - p.position[1]),
                  footprint_radius(o) + footprint_radius(p))
            << o.name << " overlaps " << p.name << " in seed " << seed;
      }
    }
  }
}

int graspable_count(const TabletopScene& scene) {
  int n = 0;
  for (const TabletopObject& o : scene.objects) n += o.graspable() ? 1 : 0;
  return n;
}

TEST(TabletopScene, KeepGraspablesDropsObjectsAndMovesNone) {
  std::set<std::string> kept_names;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const TabletopScene full = sample_scene(seed);
    for (int n : {1, 2}) {
      const TabletopScene sparse = keep_graspables(full, n, seed);
      EXPECT_EQ(graspable_count(sparse), n) << "seed " << seed;
      EXPECT_GE(sparse.index_of("bin"), 0);
      EXPECT_GE(sparse.index_of("bowl"), 0);
      for (const TabletopObject& o : sparse.objects) {
        const int i = full.index_of(o.name);
        ASSERT_GE(i, 0) << o.name;
        EXPECT_EQ(o.position, full.objects[static_cast<std::size_t>(i)].position) << o.name;
        EXPECT_EQ(o.color, full.objects[static_cast<std::size_t>(i)].color) << o.name;
        if (o.graspable() && n == 1) kept_names.insert(o.name);
      }
      const TabletopScene again = keep_graspables(full, n, seed);
      ASSERT_EQ(again.objects.size(), sparse.objects.size());
      for (std::size_t i = 0; i < again.objects.size(); ++i) {
        EXPECT_EQ(again.objects[i].name, sparse.objects[i].name);
      }
    }
    EXPECT_EQ(keep_graspables(full, 0, seed).objects.size(), full.objects.size());
    EXPECT_EQ(keep_graspables(full, 99, seed).objects.size(), full.objects.size());
  }
  // The seed chooses among all kinds, not always the first graspable listed.
  EXPECT_GE(kept_names.size(), 4u);
  EXPECT_THROW(keep_graspables(sample_scene(0), -1, 0), vla::Error);
}

TEST(TabletopEnv, GraspablesSettingRunsSparseScenes) {
  EnvOptions options;
  options.render = false;
  options.settings = {{"graspables", 1}};
  const std::unique_ptr<Env> env = find_world("tabletop").make_env(options);
  auto& tabletop = dynamic_cast<TabletopEnv&>(*env);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env->reset(seed, family("pick_place"));
    EXPECT_EQ(graspable_count(tabletop.scene()), 1) << "seed " << seed;
    EXPECT_GE(tabletop.scene().index_of(tabletop.tabletop_task().steps.at(0).object), 0);
  }
  options.settings = {{"graspables", -1}};
  EXPECT_THROW(find_world("tabletop").make_env(options), vla::Error);
  options.settings = {{"graspables", 1.5}};
  EXPECT_THROW(find_world("tabletop").make_env(options), vla::Error);
}

TEST(TabletopEnv, PrivilegedStateAppendsObjectAndTarget) {
  EnvOptions options;
  options.render = false;
  const std::unique_ptr<Env> plain = find_world("tabletop").make_env(options);
  options.settings = {{"privileged_state", 1}};
  const std::unique_ptr<Env> env = find_world("tabletop").make_env(options);
  auto& tabletop = dynamic_cast<TabletopEnv&>(*env);
  const Observation base = plain->reset(3, family("pick_place"));
  const Observation obs = env->reset(3, family("pick_place"));
  ASSERT_EQ(obs.state.size(), base.state.size() + TabletopEnv::kPrivilegedStateDim);
  for (std::size_t i = 0; i < base.state.size(); ++i) EXPECT_DOUBLE_EQ(obs.state[i], base.state[i]);
  const TaskStep& step = tabletop.tabletop_task().steps.at(0);
  const ObjectState object = tabletop.object_state(step.object);
  const ObjectState target = tabletop.object_state(step.target);
  const std::size_t o = base.state.size();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(obs.state[o + k], object.pos[k], 1e-9);
    EXPECT_NEAR(obs.state[o + 5 + k], target.pos[k], 1e-9);
  }
  EXPECT_NEAR(std::hypot(obs.state[o + 3], obs.state[o + 4]), 1.0, 1e-9);
  // The values follow the object: after the expert's episode it sits in its target.
  TabletopExpert expert;
  expert.reset(tabletop);
  StepResult r;
  for (int t = 0; t < 400 && !r.done; ++t)
    r = env->step(Action::vector(expert.act(tabletop).joint_position()));
  ASSERT_TRUE(r.success);
  const Observation end = r.observation;
  EXPECT_NEAR(end.state[o], target.pos[0], 0.06);
  EXPECT_NEAR(end.state[o + 1], target.pos[1], 0.06);
  EXPECT_GT(std::hypot(end.state[o] - obs.state[o], end.state[o + 1] - obs.state[o + 1]), 0.05);
  options.settings = {{"privileged_state", 2}};
  EXPECT_THROW(find_world("tabletop").make_env(options), vla::Error);
}

TEST(TabletopIk, ReachesRandomReachableTargetsWithin5mm) {
  TabletopEnv env(small_config(false));
  env.reset(1, family("pick_place"));
  Rng rng(42);
  int solved = 0;
  for (int i = 0; i < 60; ++i) {
    const double r = rng.uniform(0.2, 0.44), bearing = rng.uniform(-1.0, 1.0);
    Pose target;
    target.pos = {r * std::cos(bearing), r * std::sin(bearing), rng.uniform(0.02, 0.25)};
    target.mat = top_down(bearing + std::numbers::pi / 2 + rng.uniform(-1.2, 1.2));
    const IkResult result = env.ik().solve(target, env.home());
    const Pose reached = env.ik().forward(result.q);
    const double err = std::hypot(reached.pos[0] - target.pos[0], reached.pos[1] - target.pos[1],
                                  reached.pos[2] - target.pos[2]);
    EXPECT_LT(err, 0.005) << "target " << target.pos[0] << ", " << target.pos[1] << ", "
                          << target.pos[2];
    if (result.converged) ++solved;
    for (int j = 0; j < kArmJoints; ++j) {
      EXPECT_GE(result.q[j], arm_spec().lower[j]);
      EXPECT_LE(result.q[j], arm_spec().upper[j]);
    }
  }
  EXPECT_GE(solved, 57);
}

TEST(TabletopEnv, SameSeedAndActionsGiveIdenticalImagesAndStates) {
  std::vector<std::string> pngs[2];
  std::vector<std::vector<double>> states[2];
  for (int run = 0; run < 2; ++run) {
    TabletopEnv env(small_config());
    Observation obs = env.reset(7, family("pick_place"));
    TabletopExpert expert;
    expert.reset(env);
    for (int i = 0; i < 6; ++i) {
      pngs[run].push_back(encode_png(obs.images.at("overhead")));
      pngs[run].push_back(encode_png(obs.images.at("front")));
      states[run].push_back(obs.state);
      obs = env.step(Action::vector(expert.act(env).joint_position())).observation;
    }
  }
  EXPECT_EQ(pngs[0], pngs[1]);
  EXPECT_EQ(states[0], states[1]);
  EXPECT_NE(pngs[0][0], pngs[0][10]);  // the arm moved
  TabletopEnv other(small_config());
  const Observation o = other.reset(8, family("pick_place"));
  EXPECT_NE(encode_png(o.images.at("overhead")), pngs[0][0]);
}

TEST(TabletopEnv, ObservationLayout) {
  TabletopConfig c = small_config();
  c.wrist_camera = true;
  TabletopEnv env(c);
  const Observation obs = env.reset(3, family("two_step"));
  ASSERT_EQ(obs.state.size(), 7u);
  EXPECT_NEAR(obs.state[6], arm_spec().max_opening, 1e-3);
  for (const char* cam : {"overhead", "front", "wrist"}) {
    ASSERT_TRUE(obs.images.count(cam)) << cam;
    EXPECT_EQ(obs.images.at(cam).width, 48);
  }
  EXPECT_FALSE(obs.instruction.empty());
  EXPECT_TRUE(obs.audio.empty());
  EXPECT_EQ(env.control_hz(), 10.0);
}

TEST(TabletopEnv, NonFiniteActionsAreRejectedAndLimitsClamped) {
  TabletopEnv env(small_config(false));
  const Observation start = env.reset(2, family("pick_place"));
  std::vector<double> bad = start.state;
  bad[2] = std::nan("");
  StepResult r = env.step(Action::vector(bad));
  EXPECT_TRUE(r.rejected);
  EXPECT_NE(r.reason.find("finite"), std::string::npos);
  EXPECT_EQ(r.observation.state, start.state);
  r = env.step(Action::vector({0.1, 0.2}));
  EXPECT_TRUE(r.rejected);
  EXPECT_EQ(r.observation.state, start.state);

  // Beyond the limits: clamped to the limit (and to the per-step jump limit), executed.
  std::vector<double> far = start.state;
  far[0] = 50.0;
  far[6] = 3.0;
  r = env.step(Action::vector(far));
  EXPECT_FALSE(r.rejected);
  EXPECT_TRUE(r.clamped);
  EXPECT_GT(r.observation.state[0], start.state[0] + 0.2);
  EXPECT_LT(r.observation.state[0], start.state[0] + env.config().max_target_step_rad + 0.05);
  for (int i = 0; i < 40; ++i) r = env.step(Action::vector(far));
  EXPECT_LE(r.observation.state[0], arm_spec().upper[0] + 0.01);
  EXPECT_GT(r.observation.state[0], arm_spec().upper[0] - 0.05);
}

TEST(TabletopEnv, ActionInterfacesAgreeOnTheJointTarget) {
  // The same expert target sent as joint position, joint delta and end-effector delta ends in
  // (nearly) the same joints.
  std::vector<std::vector<double>> finals;
  for (ActionInterface i : {ActionInterface::kJointPosition, ActionInterface::kJointDelta,
                            ActionInterface::kEndEffectorDelta}) {
    TabletopEnv env(small_config(false));
    TaskSpec t = family("pick_place");
    t.action_interface = i;
    env.reset(4, t);
    TabletopExpert expert;
    expert.reset(env);
    Observation obs;
    for (int k = 0; k < 15; ++k) {
      const ExpertAction a = expert.act(env);
      std::vector<double> v = a.joint_position();
      if (i == ActionInterface::kJointDelta) v = env.joint_delta_action(a.target, a.gripper);
      if (i == ActionInterface::kEndEffectorDelta) v = env.ee_delta_action(a.target, a.gripper);
      obs = env.step(Action::vector(v)).observation;
    }
    finals.push_back(obs.state);
  }
  for (int j = 0; j < kArmJoints; ++j) {
    EXPECT_NEAR(finals[1][j], finals[0][j], 1e-6);
    EXPECT_NEAR(finals[2][j], finals[0][j], 0.02);
  }
}

TEST(TabletopEnv, RejectsUnknownFamiliesAndNonArmInterfaces) {
  TabletopEnv env(small_config(false));
  EXPECT_THROW(env.reset(0, family("juggle")), vla::Error);
  TaskSpec t = family("pick_place");
  t.action_interface = ActionInterface::kTwist;
  EXPECT_THROW(env.reset(0, t), vla::Error);
  TabletopConfig c;
  c.control_hz = 60;
  EXPECT_THROW(TabletopEnv{c}, vla::Error);
  c.control_hz = 30;
  c.physics_hz = 500;  // not a whole multiple
  EXPECT_THROW(TabletopEnv{c}, vla::Error);
}

TEST(TabletopEnv, RegistryMakesTabletop) {
  auto env = make_env("tabletop");
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(env->physics_hz(), 500.0);
}

TEST(TabletopEnv, StayTaskSucceedsOnlyIfTheArmKeepsStill) {
  TabletopConfig c = small_config(false);
  c.stay_s = 1.0;
  TabletopEnv env(c);
  TabletopTask stay{"custom", {TaskStep{"stay", "", "", {1, 0}, 0}}, "do nothing", false};
  Observation obs = env.reset(5, stay);
  std::vector<double> hold = obs.state;
  hold[6] = 1.0;  // keep the gripper open
  StepResult r;
  for (int i = 0; i < 10 && !r.done; ++i) r = env.step(Action::vector(hold));
  EXPECT_TRUE(r.done);
  EXPECT_TRUE(r.success);
  env.reset(5, stay);
  std::vector<double> moved = hold;
  moved[0] += 0.3;
  r = env.step(Action::vector(moved));
  EXPECT_TRUE(r.done);
  EXPECT_FALSE(r.success);
}

}  // namespace
}  // namespace vla::sim::tabletop
