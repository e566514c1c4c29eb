// GET /v1/trace, /v1/trace/log, /v1/trace/frame and /v1/policy_image over a real Server and
// Session (the nav world, a tiny untrained policy, a 40-step budget): the trace lists every
// control tick of the episode in order with the world's action names and units, the chunks the
// policy predicted (its horizon × action dim, with latencies), the instruction, the episode's
// end and an operator e-stop as events; pages by tick index; the replay frame of a tick is the
// one the frame list says; the log downloads as JSON with every tick; the policy image comes at
// the policy's input size; malformed queries answer 400, a policy-only server 404. A JSON-command
// policy's commands are events and its chunks carry no rows.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "serve_fixture.h"
#include "test_client.h"
#include "vla/core/image.h"
#include "vla/serve/server.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

TEST(TraceRoutes, TheTraceOfAnEpisodeListsItsTicksChunksEventsAndFrames) {
  constexpr int kMaxSteps = 40;
  SessionServer t("nav", [](runtime::RuntimeConfig& c) { c.robot.max_steps = kMaxSteps; });
  const int port = t.port;
  const runtime::ActionSourceInfo info = t.source->info();

  json j = get_json(port, "/v1/trace");
  EXPECT_EQ(j["episode"], 1);
  EXPECT_TRUE(j["ticks"].empty()) << "no tick before an instruction";
  EXPECT_EQ(j["action_names"], json({"v", "omega"}));
  EXPECT_EQ(j["action_units"], json({"m/s", "rad/s"}));

  post_json(port, "/v1/instruction", {{"instruction", t.instruction()}});
  ASSERT_TRUE(eventually([&] { return get_json(port, "/v1/status")["state"] == "done"; }, 30.0));
  ASSERT_TRUE(eventually([&] { return get_json(port, "/v1/trace")["ended"] == true; }, 5.0));

  j = get_json(port, "/v1/trace");
  const json& ticks = j["ticks"];
  const std::int64_t total = j["ticks_total"];
  ASSERT_EQ(static_cast<std::int64_t>(ticks.size()), total) << "stride 1: every tick listed";
  EXPECT_GE(total, kMaxSteps) << "at least one tick per robot step";
  int moving = 0;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    ASSERT_EQ(ticks[i]["i"], static_cast<std::int64_t>(i));
    if (i > 0) {
      ASSERT_GT(ticks[i]["t"].get<double>(), ticks[i - 1]["t"].get<double>());
    }
    ASSERT_EQ(ticks[i]["position"].size(), 2u);
    if (!ticks[i]["stopped"].get<bool>()) {
      ASSERT_EQ(ticks[i]["action"].size(), 2u);
      ++moving;
    } else {
      ASSERT_FALSE(ticks[i]["reason"].get<std::string>().empty());
    }
  }
  EXPECT_EQ(moving, kMaxSteps) << "the robot steps once per tick it moves";
  EXPECT_TRUE(ticks.back()["stopped"].get<bool>()) << "the episode's end brakes";

  ASSERT_GE(j["chunks"].size(), 1u);
  for (const json& c : j["chunks"]) {
    ASSERT_EQ(c["rows"].size(), static_cast<std::size_t>(info.horizon));
    ASSERT_EQ(c["rows"][0].size(), static_cast<std::size_t>(info.action_dim));
    ASSERT_GT(c["latency_s"].get<double>(), 0.0);
    ASSERT_GE(c["start_s"].get<double>(), 0.0);
  }
  const json& events = j["events"];
  ASSERT_GE(events.size(), 2u) << events.dump();
  EXPECT_EQ(events.front()["kind"], "instruction");
  EXPECT_EQ(events.front()["text"], t.instruction());
  EXPECT_EQ(events.back()["kind"], "end");
  EXPECT_EQ(events.back()["tick"], total - 1);

  // Pages by tick index.
  const json page = get_json(port, "/v1/trace?since=10&max=5");
  ASSERT_EQ(page["ticks"].size(), 5u);
  EXPECT_EQ(page["ticks"][0]["i"], 10);
  EXPECT_EQ(page["next"], 15);
  EXPECT_EQ(http_request(port, "GET", "/v1/trace?since=abc").status, 400);
  EXPECT_EQ(http_request(port, "GET", "/v1/trace/frame?tick=-1").status, 400);

  // The replay frame of a tick: the newest frame listed at or before it.
  const json& frames = j["frames"];
  ASSERT_GE(frames.size(), 2u) << "frames kept while the robot moved";
  const std::int64_t probe = frames[1]["tick"].get<std::int64_t>() + 1;
  std::uint64_t expected = 0;
  for (const json& f : frames) {
    if (f["tick"].get<std::int64_t>() <= probe) expected = f["id"];
  }
  const HttpResult frame =
      http_request(port, "GET", "/v1/trace/frame?tick=" + std::to_string(probe));
  ASSERT_EQ(frame.status, 200);
  EXPECT_EQ(frame.headers.at("content-type"), "image/jpeg");
  EXPECT_EQ(frame.headers.at("x-frame-id"), std::to_string(expected));
  EXPECT_FALSE(decode_jpeg(frame.body).empty());

  // The download: every tick, the chunks' latencies, a file name.
  const HttpResult log = http_request(port, "GET", "/v1/trace/log");
  ASSERT_EQ(log.status, 200);
  EXPECT_NE(log.headers.at("content-disposition").find("episode-1.json"), std::string::npos);
  const json doc = json::parse(log.body);
  EXPECT_EQ(doc["ticks"].size(), ticks.size());
  EXPECT_EQ(doc["latency_s"].size(), doc["chunks"].size());
  EXPECT_EQ(doc["source"]["world"], "nav");

  // The policy's own input: its resolution, not the display camera's.
  const HttpResult png = http_request(port, "GET", "/v1/policy_image");
  ASSERT_EQ(png.status, 200);
  const Image seen = decode_png(png.body);
  EXPECT_EQ(seen.width, info.image_width);
  EXPECT_EQ(seen.height, info.image_height);

  // A new episode starts a new trace; an operator e-stop is an event of it.
  post_json(port, "/v1/episode", json::object());
  j = get_json(port, "/v1/trace");
  EXPECT_EQ(j["episode"], 2);
  EXPECT_TRUE(j["ticks"].empty());
  post_json(port, "/v1/instruction", {{"instruction", t.instruction()}});
  post_json(port, "/v1/estop", {{"reason", "trace test e-stop"}});
  ASSERT_TRUE(eventually(
      [&] {
        const json now = get_json(port, "/v1/trace");
        for (const json& e : now["events"]) {
          if (e["kind"] == "estop" && e["text"] == "trace test e-stop") return true;
        }
        return false;
      },
      5.0))
      << get_json(port, "/v1/trace")["events"].dump() << "\n"
      << get_json(port, "/v1/status")["safety"].dump();
  t.server->stop();
}

TEST(TraceRoutes, JsonCommandsAreEventsAndTheirChunksCarryNoRows) {
  auto f = start_server(ServerConfig{}, /*with_session=*/true, "json");
  post_json(f->port, "/v1/instruction", {{"instruction", "go to the medkit"}});
  json j;
  ASSERT_TRUE(eventually(
      [&] {
        j = get_json(f->port, "/v1/trace");
        for (const json& e : j["events"]) {
          if (e["kind"] == "command") return true;
        }
        return false;
      },
      20.0))
      << j.dump();
  ASSERT_GE(j["chunks"].size(), 1u);
  for (const json& c : j["chunks"]) {
    EXPECT_TRUE(c["rows"].empty()) << "a command's signature is not a chunk of actions";
    EXPECT_GT(c["latency_s"].get<double>(), 0.0);
  }
  for (const json& e : j["events"]) {
    if (e["kind"] == "command") {
      EXPECT_TRUE(json::accept(e["text"].get<std::string>())) << e["text"];
    }
  }
}

TEST(TraceRoutes, APolicyOnlyServerHasNoTrace) {
  auto f = start_server(ServerConfig{}, /*with_session=*/false);
  EXPECT_EQ(http_request(f->port, "GET", "/v1/trace").status, 404);
  EXPECT_EQ(http_request(f->port, "GET", "/v1/trace/frame?tick=0").status, 404);
  EXPECT_EQ(http_request(f->port, "GET", "/v1/policy_image").status, 404);
}

}  // namespace
}  // namespace vla::serve::testing
