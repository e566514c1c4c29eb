// DAgger episodes: the policy drives, every stored action is the scripted expert's twist for
// the stored state, settings land in env_args, recording resumes, bad options are refused.
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/collect/dagger_recorder.h"
#include "vla/collect/episode_recorder.h"
#include "vla/core/error.h"
#include "vla/data/episode_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {

const sim::World& nav() {
  return sim::find_world("nav");
}

DaggerOptions small_twist_options() {
  DaggerOptions o;
  o.episodes = 2;
  o.seed = 5;
  o.max_steps = 6;
  o.env.image_width = 32;
  o.env.image_height = 32;
  o.policy_dir = "tiny";
  return o;
}

TEST(Dagger, LabelsThePolicysStatesWithTheExpertAndResumes) {
  auto policy = testing::tiny_policy("flow");
  const auto dir = testing::fresh_dir("dagger");
  DaggerOptions o = small_twist_options();
  int called = 0;
  o.on_episode = [&](int, const data::Episode&) { ++called; };
  EXPECT_EQ(record_dagger_episodes(dir, nav(), *policy, o), 2);
  EXPECT_EQ(called, 2);

  data::EpisodeReader reader(dir);
  ASSERT_EQ(reader.size(), 2);
  EXPECT_EQ(reader.env_args()["dagger"]["policy"], "tiny");
  EXPECT_EQ(reader.env_args()["dagger"]["replan_every"], 1);
  EXPECT_EQ(reader.env_args()["action_interface"], "twist");
  const data::Episode e = reader.read(0);
  EXPECT_EQ(e.action_interface, "twist");
  EXPECT_EQ(e.target, "ball");
  ASSERT_GE(e.num_samples(), 1u);
  EXPECT_LE(e.num_samples(), 6u);
  EXPECT_EQ(e.front.size(), e.num_samples());
  EXPECT_EQ(e.front[0].width, 32);

  // Replay the episode's states: each label is the expert's twist where the robot was.
  const auto env = nav().make_env(recording_env_options(nav(), o.env));
  sim::TaskSpec task;
  task.target = e.target;
  task.action_interface = sim::ActionInterface::kTwist;
  env->reset(e.seed, task);
  for (std::size_t t = 0; t < e.num_samples(); ++t) {
    ASSERT_TRUE(nav().place(*env, e.states[t])) << "step " << t;
    const sim::Action label = nav().make_expert(sim::ActionInterface::kTwist)->next(*env);
    ASSERT_EQ(label.values.size(), 2u);
    EXPECT_NEAR(e.actions[t][0], label.values[0], 1e-9) << "step " << t;
    EXPECT_NEAR(e.actions[t][1], label.values[1], 1e-9) << "step " << t;
  }

  // Resume: one more episode is appended, the first two are untouched.
  o.episodes = 3;
  called = 0;
  EXPECT_EQ(record_dagger_episodes(dir, nav(), *policy, o), 3);
  EXPECT_EQ(called, 1);
  EXPECT_EQ(data::EpisodeReader(dir).read(0).states, e.states);
}

TEST(Dagger, RefusesJsonPoliciesAndBadOptions) {
  const auto dir = testing::fresh_dir("dagger_bad");
  auto json = testing::tiny_policy("json");
  EXPECT_THROW(record_dagger_episodes(dir, nav(), *json, small_twist_options()), Error);
  auto flow = testing::tiny_policy("flow");
  DaggerOptions bad = small_twist_options();
  bad.beta = 1.5;
  try {
    record_dagger_episodes(dir, nav(), *flow, bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("beta"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vla::collect
