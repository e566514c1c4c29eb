// The runtime with real (tiny, untrained) policies: the policy source's validation and output,
// the executor driving the nav simulator for a second, and a Session writing an episode log
// that EpisodeReader reads back.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "test_robot.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/data/episode_dataset.h"
#include "vla/runtime/executor.h"
#include "vla/runtime/policy_source.h"
#include "vla/runtime/session.h"
#include "vla/runtime/sim_robot.h"

namespace vla::runtime {
namespace {

using testing::wait_for;

Observation good_observation() {
  Observation o;
  o.images["front"] = Image(32, 24, 3);
  o.instruction = "go to the red ball";
  return o;
}

ActionRequest request_of(Observation o, std::uint64_t sequence, std::uint64_t seed) {
  ActionRequest r;
  r.observation = std::move(o);
  r.sequence = sequence;
  r.seed = seed;
  return r;
}

std::string error_of(ActionSource& source, const Observation& o) {
  try {
    source.infer(request_of(o, 1, 0));
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument);
    return e.what();
  }
  return "";
}

TEST(PolicySource, ValidatesTheObservationBeforeInference) {
  auto config = vla::testing::tiny_eval_config("flow");
  config.state_dim = 5;
  auto p = policy::Policy::create(config, vla::testing::cached_command_tokenizer_json(), 0);
  p->model()->eval();
  auto source = make_policy_source(p);
  Observation o = good_observation();
  o.state = {0, 0, 0, 0, 0};
  EXPECT_EQ(error_of(*source, o), "");

  Observation bad = o;
  bad.images.clear();
  EXPECT_NE(error_of(*source, bad).find("camera 'front'"), std::string::npos);
  bad = o;
  bad.images["front"] = Image(32, 24, 1);
  EXPECT_NE(error_of(*source, bad).find("RGB"), std::string::npos);
  bad = o;
  bad.images["front"] = Image(4, 4, 3);
  EXPECT_NE(error_of(*source, bad).find("4x4"), std::string::npos);
  bad = o;
  bad.state = {1.0};
  EXPECT_NE(error_of(*source, bad).find("state has 1 values"), std::string::npos);
  bad = o;
  bad.state[2] = std::nan("");
  EXPECT_NE(error_of(*source, bad).find("finite"), std::string::npos);
  bad = o;
  bad.instruction = "";
  EXPECT_NE(error_of(*source, bad).find("empty"), std::string::npos);
  bad.instruction = std::string(513, 'a');
  EXPECT_NE(error_of(*source, bad).find("513 bytes"), std::string::npos);
  bad.instruction = "go to \xc3\x28";
  EXPECT_NE(error_of(*source, bad).find("UTF-8"), std::string::npos);

  auto training = policy::Policy::create(config, vla::testing::cached_command_tokenizer_json(), 0);
  EXPECT_THROW(make_policy_source(training), Error);  // still in training mode
  EXPECT_THROW(make_policy_source(nullptr), Error);
}

TEST(PolicySource, ReturnsChunksThatDependOnlyOnTheSeed) {
  auto source = make_policy_source(vla::testing::tiny_policy("flow"));
  const ActionSourceInfo info = source->info();
  EXPECT_EQ(info.head, "flow");
  EXPECT_EQ(info.horizon, 4);
  EXPECT_EQ(info.action_dim, 2);
  EXPECT_FALSE(info.json_commands);
  ASSERT_EQ(info.cameras, std::vector<std::string>{"front"});
  const ActionReply a = source->infer(request_of(good_observation(), 7, 42));
  const ActionReply b = source->infer(request_of(good_observation(), 8, 42));
  const ActionReply c = source->infer(request_of(good_observation(), 9, 43));
  EXPECT_EQ(a.sequence, 7u);
  ASSERT_EQ(a.actions.size(), 4u);
  ASSERT_EQ(a.actions[0].size(), 2u);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_NE(a.actions, c.actions);
  EXPECT_GT(a.latency_s, 0.0);

  auto json = make_policy_source(vla::testing::tiny_policy("json"));
  const ActionReply j = json->infer(request_of(good_observation(), 1, 0));
  EXPECT_TRUE(json->info().json_commands);
  EXPECT_FALSE(j.command_text.empty());
  EXPECT_EQ(j.actions.size(), 1u);
}

SimRobotConfig small_robot() {
  SimRobotConfig c;
  c.image_width = c.image_height = 32;
  return c;
}

// A think request: the policy's own answer (fresh) when none is sent, else acts on the sent one.
TEST(PolicySource, ThinkRequestsAnswerFirstOrActOnTheCachedAnswer) {
  const auto policy = vla::testing::tiny_policy("flow");
  auto source = make_policy_source(policy);
  ActionRequest request = request_of(good_observation(), 1, 4);
  request.think = true;
  const ActionReply fresh = source->infer(request);
  EXPECT_TRUE(fresh.thought_fresh);
  EXPECT_EQ(fresh.thought, policy->answer(request.observation, 24));
  request.thought = "Task: go to the medical kit";
  const ActionReply cached = source->infer(request);
  EXPECT_FALSE(cached.thought_fresh);
  EXPECT_EQ(cached.thought, request.thought);
  // The same actions as a plain request whose instruction already holds that answer.
  ActionRequest told = request_of(good_observation(), 1, 4);
  told.observation.instruction = "go to the red ball Task: go to the medical kit";
  EXPECT_EQ(source->infer(told).actions, cached.actions);
  EXPECT_TRUE(source->infer(told).thought.empty());
  // A JSON-command policy cannot think: the request is refused, naming why.
  auto json = make_policy_source(vla::testing::tiny_policy("json"));
  EXPECT_THROW(json->infer(request), Error);
}

// cache_latent: the reply hands back the prefix it encoded; a request carrying it acts on that
// prefix (the same actions for the same seed whatever the new image), one without re-encodes.
TEST(PolicySource, CachedLatentActsOnThePrefixItWasEncodedFrom) {
  const auto policy = vla::testing::tiny_policy("flow");
  auto source = make_policy_source(policy);
  ActionRequest request = request_of(good_observation(), 1, 4);
  request.cache_latent = true;
  const ActionReply first = source->infer(request);
  ASSERT_TRUE(first.latent);
  EXPECT_TRUE(first.latent_fresh);
  // Without caching the reply is the same and carries no handle.
  ActionRequest plain = request_of(good_observation(), 1, 4);
  const ActionReply uncached = source->infer(plain);
  EXPECT_EQ(uncached.actions, first.actions);
  EXPECT_FALSE(uncached.latent);

  ActionRequest later = request;
  Image& image = later.observation.images["front"];
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = static_cast<std::uint8_t>((i * 37) % 251);
  }
  const ActionReply reencoded = source->infer(later);
  EXPECT_NE(reencoded.actions, first.actions) << "the image does not reach the actions";
  later.latent = first.latent;
  const ActionReply reused = source->infer(later);
  EXPECT_FALSE(reused.latent_fresh);
  EXPECT_EQ(reused.latent, first.latent);
  EXPECT_EQ(reused.actions, first.actions);  // the held prefix, the same noise
  // A new answer is a new prefix: a think request without a cached answer re-encodes.
  later.think = true;
  EXPECT_TRUE(source->infer(later).latent_fresh);
  // A JSON-command policy's text is its action: nothing is cached.
  auto json = make_policy_source(vla::testing::tiny_policy("json"));
  EXPECT_FALSE(json->infer(request).latent);
}

TEST(PolicyExecutor, ATinyPolicyDrivesTheSimulatorForTwentyTicks) {
  auto robot = std::make_shared<SimRobot>(small_robot(), 11, "ball");
  auto source = make_policy_source(vla::testing::tiny_policy("flow"));
  Executor ex(robot, source);
  ex.set_instruction("go to the red ball");
  ex.start();
  // Poll instead of sleeping a fixed second: on a loaded 2-core machine the 50 Hz loop can fall
  // behind, and this test checks behaviour, not speed. The deadline only bounds a hang.
  ExecutorStatus st = ex.status();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((st.control.ticks <= 20 || st.chunks_accepted == 0) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    st = ex.status();
  }
  ex.stop();
  EXPECT_GT(st.control.ticks, 20);
  EXPECT_GT(st.control.period_s.count, 10);
  EXPECT_GT(st.control.period_s.p50, 0.01);
  EXPECT_GE(st.control.jitter_s.max, 0.0);
  EXPECT_GE(st.inference_calls, 1);
  EXPECT_GT(st.inference_latency_s.count, 0);
  EXPECT_GT(st.chunks_accepted, 0);
  EXPECT_EQ(st.inference_errors, 0) << st.last_error;
  EXPECT_EQ(st.current_chunk.size(), 4u);
  EXPECT_GT(robot->status().steps, 0);
}

TEST(Session, RunsLogsAnEpisodeAndReportsStatus) {
  const auto dir = vla::testing::fresh_dir("runtime_session_log");
  RuntimeConfig cfg;
  cfg.seed = 5;
  cfg.target = "ball";
  cfg.robot = small_robot();
  cfg.episode_log_dir = (dir / "log").string();
  cfg.log_every = 2;
  cfg.frame_hz = 20;
  {
    auto session = make_sim_session(cfg, make_policy_source(vla::testing::tiny_policy("flow")));
    EXPECT_EQ(session->status().state, SessionState::kIdle);
    EXPECT_THROW(session->set_instruction(std::string("bad \xff")), Error);
    session->set_instruction("go to the soccer ball");
    ASSERT_TRUE(wait_for([&] { return session->status().executor.control_ticks > 30; }, 10.0));
    std::uint64_t id = 0;
    ASSERT_TRUE(wait_for([&] { return session->latest_frame(&id).has_value(); }, 5.0));
    EXPECT_EQ(session->latest_frame()->width, 32);
    EXPECT_GT(id, 0u);

    SessionStatus st = session->status();
    EXPECT_TRUE(st.state == SessionState::kRunning || st.state == SessionState::kEstopped ||
                st.state == SessionState::kDone);
    nlohmann::json j = to_json(st);
    EXPECT_EQ(j["instruction"], "go to the soccer ball");
    EXPECT_TRUE(j.contains("safety"));
    EXPECT_TRUE(j["loop"]["period_s"]["count"].get<int>() > 0);
    EXPECT_EQ(j["source"]["head"], "flow");
    EXPECT_EQ(session->scene()["target"], "ball");

    session->estop("operator");
    EXPECT_EQ(session->status().state, SessionState::kEstopped);
    EXPECT_EQ(to_json(session->status())["safety"]["latched"], true);
    session->reset_estop();
    // The robot may latch again by itself (a collision), never for the cleared e-stop.
    EXPECT_EQ(session->status().safety.latch_reason.find("operator"), std::string::npos);
    EXPECT_EQ(session->status().safety.counters.estop, 1);

    session->new_episode(6, "medkit");
    st = session->status();
    EXPECT_EQ(st.state, SessionState::kIdle);
    EXPECT_EQ(st.episode, 2);
    EXPECT_EQ(st.target, "medkit");
    EXPECT_EQ(st.episodes_logged, 1);
    EXPECT_THROW(session->new_episode(7, "unicorn"), Error);
  }
  data::EpisodeReader reader(dir / "log");
  ASSERT_EQ(reader.size(), 1);
  const data::Episode e = reader.read(0);
  EXPECT_EQ(e.instruction, "go to the soccer ball");
  EXPECT_EQ(e.target, "ball");
  EXPECT_EQ(e.seed, 5u);
  EXPECT_EQ(e.action_interface, "twist");
  ASSERT_GT(e.num_samples(), 5u);
  EXPECT_EQ(e.front.size(), e.num_samples());
  EXPECT_EQ(e.front[0].width, 32);
  EXPECT_EQ(e.timestamps.size(), e.num_samples());
  for (std::size_t i = 1; i < e.timestamps.size(); ++i) {
    EXPECT_GT(e.timestamps[i], e.timestamps[i - 1]);
  }
  EXPECT_EQ(e.states[0].size(), 5u);
  EXPECT_EQ(e.actions[0].size(), 2u);
  EXPECT_EQ(e.dones.back(), 1);
  const nlohmann::json meta = nlohmann::json::parse(e.metadata);
  EXPECT_EQ(meta["robot_time_s"].size(), e.num_samples());
  bool estop_logged = false;
  for (const auto& i : meta["interventions"]) estop_logged = estop_logged || i["kind"] == "estop";
  EXPECT_TRUE(estop_logged);
  EXPECT_EQ(meta["instructions"][0]["instruction"], "go to the soccer ball");
}

}  // namespace
}  // namespace vla::runtime
