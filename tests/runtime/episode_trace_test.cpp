// EpisodeTrace (the console's per-episode record): episode-relative times, the end of the
// episode, thinning at the caps (bounded memory, the whole episode still covered), paging by
// tick index, chunks, safety events without duplicates, the replay frame of a tick, and the
// action units the plots label their axes with.
#include "vla/runtime/episode_trace.h"

#include <gtest/gtest.h>

#include <thread>

namespace vla::runtime {
namespace {

TickRecord tick_at(double t, double v, bool done = false) {
  TickRecord r;
  r.time_s = t;
  r.robot.position = {v, 2.0 * v};
  r.robot.velocity = {v, 0.0};
  r.robot.state = {v, 2.0 * v, 0.5, v, 0.0};
  r.robot.episode_done = done;
  r.action = {v, -v};
  return r;
}

Image gray(int shade) {
  Image img(8, 8, 3);
  for (auto& p : img.pixels) p = static_cast<std::uint8_t>(shade);
  return img;
}

TEST(EpisodeTrace, TicksAreEpisodeRelativeAndStopAtTheEpisodesEnd) {
  EpisodeTrace trace;
  trace.set_layout({"v", "omega"}, sim::ActionInterface::kTwist, {"x", "y", "yaw", "v", "omega"});
  trace.begin(7, 100.0);
  trace.record_tick(tick_at(100.02, 0.1));
  TickRecord stopped = tick_at(100.04, 0.2);
  stopped.action.clear();
  stopped.stopped = true;
  stopped.stop_reason = "stale";
  trace.record_tick(stopped);
  trace.record_tick(tick_at(100.06, 0.3, /*done=*/true));
  trace.record_tick(tick_at(100.08, 0.4));  // braking after the end: not recorded

  const nlohmann::json j = trace.to_json();
  EXPECT_EQ(j["episode"], 7);
  EXPECT_EQ(j["ticks_total"], 3);
  EXPECT_EQ(j["ended"], true);
  ASSERT_EQ(j["ticks"].size(), 3u);
  EXPECT_EQ(j["ticks"][0]["i"], 0);
  EXPECT_NEAR(j["ticks"][0]["t"].get<double>(), 0.02, 1e-9);
  EXPECT_EQ(j["ticks"][0]["action"], nlohmann::json({0.1, -0.1}));
  EXPECT_EQ(j["ticks"][0]["position"], nlohmann::json({0.1, 0.2}));
  EXPECT_EQ(j["ticks"][1]["stopped"], true);
  EXPECT_EQ(j["ticks"][1]["reason"], "stale");
  EXPECT_TRUE(j["ticks"][1]["action"].empty());
  ASSERT_EQ(j["events"].size(), 1u);
  EXPECT_EQ(j["events"][0]["kind"], "end");
  EXPECT_EQ(j["events"][0]["tick"], 2);
  EXPECT_EQ(j["action_units"], nlohmann::json({"m/s", "rad/s"}));
  EXPECT_EQ(j["action_labels"], nlohmann::json({"v", "ω"}));
  EXPECT_EQ(j["state_names"].size(), 5u);

  trace.begin(8, 200.0);  // a new episode forgets the old one
  const nlohmann::json k = trace.to_json();
  EXPECT_EQ(k["episode"], 8);
  EXPECT_TRUE(k["ticks"].empty());
  EXPECT_TRUE(k["events"].empty());
  EXPECT_EQ(k["ended"], false);
}

TEST(EpisodeTrace, ALongEpisodeIsThinnedToTheCapAndStaysCoveredEndToEnd) {
  EpisodeTrace trace;
  trace.begin(1, 0.0);
  const std::int64_t n = 3 * static_cast<std::int64_t>(EpisodeTrace::kMaxTicks) + 17;
  for (std::int64_t i = 0; i < n; ++i) {
    trace.record_tick(tick_at(0.02 * static_cast<double>(i), 0.0, /*done=*/i == n - 1));
  }
  const nlohmann::json j = trace.to_json(0, 0, EpisodeTrace::kMaxTicks + 1);
  const nlohmann::json& ticks = j["ticks"];
  EXPECT_LE(ticks.size(), EpisodeTrace::kMaxTicks + 1) << "bounded";
  EXPECT_GT(ticks.size(), EpisodeTrace::kMaxTicks / 2) << "thinned by halves, not emptied";
  EXPECT_EQ(j["ticks_total"], n);
  EXPECT_EQ(j["tick_stride"], 4);
  EXPECT_EQ(ticks.front()["i"], 0);
  EXPECT_EQ(ticks.back()["i"], n - 1) << "the episode's last tick is kept";
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    ASSERT_LT(ticks[k - 1]["i"].get<std::int64_t>(), ticks[k]["i"].get<std::int64_t>());
    ASSERT_LE(ticks[k]["i"].get<std::int64_t>() - ticks[k - 1]["i"].get<std::int64_t>(), 4)
        << "no gap wider than the stride";
  }
}

TEST(EpisodeTrace, PagesByTickIndex) {
  EpisodeTrace trace;
  trace.begin(1, 0.0);
  for (int i = 0; i < 10; ++i) trace.record_tick(tick_at(0.02 * i, i));
  const nlohmann::json first = trace.to_json(0, 0, 4);
  ASSERT_EQ(first["ticks"].size(), 4u);
  EXPECT_EQ(first["next"], 4);
  const nlohmann::json rest = trace.to_json(first["next"].get<std::int64_t>(), 0, 100);
  ASSERT_EQ(rest["ticks"].size(), 6u);
  EXPECT_EQ(rest["ticks"][0]["i"], 4);
  EXPECT_EQ(rest["next"], 10);
  EXPECT_TRUE(trace.to_json(10)["ticks"].empty());
}

TEST(EpisodeTrace, ChunksCarryTheirStartTimeRowsAndLatency) {
  EpisodeTrace trace;
  trace.begin(1, 10.0);
  ActionReply reply;
  reply.sequence = 5;
  reply.actions = {{0.1, 0.0}, {0.2, 0.1}};
  reply.dt_s = 0.1;
  reply.latency_s = 0.042;
  trace.record_chunk(reply, 10.5);
  reply.sequence = 6;
  trace.record_chunk(reply, 10.7);
  const nlohmann::json j = trace.to_json(0, 1);
  EXPECT_EQ(j["chunks_total"], 2);
  ASSERT_EQ(j["chunks"].size(), 1u) << "chunks_since=1 skips the first";
  EXPECT_EQ(j["chunks"][0]["sequence"], 6);
  EXPECT_NEAR(j["chunks"][0]["start_s"].get<double>(), 0.7, 1e-9);
  EXPECT_DOUBLE_EQ(j["chunks"][0]["latency_s"].get<double>(), 0.042);
  EXPECT_EQ(j["chunks"][0]["rows"], nlohmann::json({{0.1, 0.0}, {0.2, 0.1}}));
}

TEST(EpisodeTrace, SafetyEventsAreNotedOnceAndOnlyThisEpisodes) {
  EpisodeTrace trace;
  trace.begin(2, 50.0);
  for (int i = 0; i < 5; ++i) trace.record_tick(tick_at(50.0 + 0.02 * i, 0.0));
  SafetySnapshot s;
  s.recent.push_back({40.0, 41.0, InterventionKind::kStale, "old episode", 1});
  s.recent.push_back({50.05, 50.07, InterventionKind::kVelocityClamp, "v clamped", 2});
  s.pinned.push_back({50.09, 50.09, InterventionKind::kEstop, "test e-stop", 1});
  s.recent.push_back(s.pinned.back());
  trace.note_safety(s);
  trace.note_safety(s);  // the frame thread sees the same snapshot many times
  trace.note("instruction", "go to the ball", 50.01);
  const nlohmann::json events = trace.to_json()["events"];
  ASSERT_EQ(events.size(), 3u) << events.dump();
  EXPECT_EQ(events[0]["kind"], "instruction");
  EXPECT_EQ(events[0]["text"], "go to the ball");
  EXPECT_EQ(events[1]["kind"], "velocity_clamp");
  EXPECT_EQ(events[1]["tick"], 3) << "the first tick after it (t=0.06)";
  EXPECT_EQ(events[1]["count"], 2);
  EXPECT_EQ(events[2]["kind"], "estop");
  EXPECT_EQ(events[2]["text"], "test e-stop");
  EXPECT_NEAR(events[2]["t"].get<double>(), 0.09, 1e-9);
}

TEST(EpisodeTrace, ClampBurstsAreOneEventPerKindWithACount) {
  EpisodeTrace trace;
  trace.begin(1, 0.0);
  SafetySnapshot s;
  // Velocity and acceleration clamps alternate every tick for 0.5 s (they never merge in the
  // safety layer's ring), then one more velocity clamp 3 s later: a new burst.
  for (int k = 0; k < 25; ++k) {
    const double t = 0.02 * k;
    s.recent.push_back(
        {t, t, k % 2 ? InterventionKind::kVelocityClamp : InterventionKind::kAccelerationClamp,
         "clamped", 1});
  }
  trace.note_safety(s);
  s.recent.push_back({3.5, 3.5, InterventionKind::kVelocityClamp, "clamped", 1});
  trace.note_safety(s);
  const nlohmann::json events = trace.to_json()["events"];
  ASSERT_EQ(events.size(), 3u) << events.dump();
  EXPECT_EQ(events[0]["kind"], "acceleration_clamp");
  EXPECT_EQ(events[0]["count"], 13);
  EXPECT_EQ(events[1]["kind"], "velocity_clamp");
  EXPECT_EQ(events[1]["count"], 12);
  EXPECT_NEAR(events[1]["last_t"].get<double>(), 0.46, 1e-9);
  EXPECT_EQ(events[2]["count"], 1);
  EXPECT_NEAR(events[2]["t"].get<double>(), 3.5, 1e-9);
}

TEST(EpisodeTrace, TheFrameOfATickIsTheNewestKeptBeforeIt) {
  EpisodeTrace trace;
  trace.begin(1, 0.0);
  EXPECT_EQ(trace.frame_at(0), nullptr);
  EXPECT_TRUE(trace.wants_frame(0.0)) << "the first frame is always kept";
  trace.offer_frame(11, gray(10), 0.0);
  EXPECT_FALSE(trace.wants_frame(1.0)) << "no tick since: nothing new to show";
  for (int i = 0; i < 10; ++i) trace.record_tick(tick_at(0.02 * i, 0.0));
  EXPECT_FALSE(trace.wants_frame(0.1)) << "sooner than kFrameIntervalS";
  trace.offer_frame(12, gray(20), 0.1);  // refused
  trace.offer_frame(13, gray(30), 0.3);
  for (int i = 0; i < 10; ++i) trace.record_tick(tick_at(0.2 + 0.02 * i, 0.0));
  trace.offer_frame(14, gray(40), 0.6);

  const nlohmann::json frames = trace.to_json()["frames"];
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1]["id"], 13);
  EXPECT_EQ(frames[1]["tick"], 10);
  EXPECT_EQ(trace.frame_at(0)->id, 11u);
  EXPECT_EQ(trace.frame_at(9)->id, 11u);
  EXPECT_EQ(trace.frame_at(10)->id, 13u);
  EXPECT_EQ(trace.frame_at(19)->id, 13u);
  EXPECT_EQ(trace.frame_at(1000)->id, 14u);
  const Image back = decode_jpeg(*trace.frame_at(10)->jpeg);
  EXPECT_EQ(back.width, 8);
  EXPECT_NEAR(back.at(4, 4, 0), 30, 3) << "the frame's own pixels";
}

TEST(EpisodeTrace, FramesAreThinnedAtTheirCap) {
  EpisodeTrace trace;
  trace.begin(1, 0.0);
  const Image img = gray(0);
  double t = 0.0;
  for (std::size_t k = 0; k < 3 * EpisodeTrace::kMaxFrames; ++k) {
    trace.record_tick(tick_at(t, 0.0));
    t += 1.0;  // past any interval
    trace.offer_frame(k, img, t);
  }
  const nlohmann::json frames = trace.to_json()["frames"];
  EXPECT_LE(frames.size(), EpisodeTrace::kMaxFrames);
  EXPECT_GT(frames.size(), EpisodeTrace::kMaxFrames / 2);
  EXPECT_EQ(frames.front()["id"], 0);
}

TEST(EpisodeTrace, ConcurrentWritersAndReadersAgree) {
  EpisodeTrace trace;
  trace.begin(1, 0.0);
  constexpr int kTicks = 5000;
  std::thread writer([&] {
    for (int i = 0; i < kTicks; ++i) trace.record_tick(tick_at(0.02 * i, 0.0));
  });
  std::int64_t seen = 0;
  while (seen < kTicks) {
    const nlohmann::json page = trace.to_json(seen, 0, 500);
    for (const nlohmann::json& t : page["ticks"]) ASSERT_EQ(t["i"], seen++);
  }
  writer.join();
  EXPECT_EQ(trace.ticks_total(), kTicks);
}

TEST(EpisodeTrace, ActionUnitsByName) {
  using sim::ActionInterface;
  EXPECT_EQ(action_unit("v", ActionInterface::kTwist), "m/s");
  EXPECT_EQ(action_unit("omega", ActionInterface::kTwist), "rad/s");
  EXPECT_EQ(action_unit("dz", ActionInterface::kEndEffectorDelta), "m");
  EXPECT_EQ(action_unit("drz", ActionInterface::kEndEffectorDelta), "rad");
  EXPECT_EQ(action_unit("shoulder_pan", ActionInterface::kJointPosition), "rad");
  EXPECT_EQ(action_unit("gripper", ActionInterface::kJointPosition), "0–1, 1 = open");
  EXPECT_EQ(action_unit("mystery", ActionInterface::kEndEffectorDelta), "");
  EXPECT_EQ(action_label("dx"), "Δx");
}

}  // namespace
}  // namespace vla::runtime
