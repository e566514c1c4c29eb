// Operator safety over REST, on a real Server, Session and SimRobot with a tiny policy: after
// POST /v1/reset the robot stays stopped (steps do not advance) until POST /v1/start; the status
// reports the held state, per-episode counters and the e-stop pinned with an episode time.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve_fixture.h"
#include "test_client.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

int steps_of(const json& s) {
  return s.value("steps", -1);
}

TEST(EstopReset, ResetHoldsTheRobotUntilStart) {
  auto f = start_server();
  const int port = f->port;
  HttpResult r = http_request(port, "POST", "/v1/start", "");
  EXPECT_EQ(r.status, 400) << r.body;  // nothing to start yet
  EXPECT_NE(r.body.find("instruction"), std::string::npos) << r.body;

  r = http_request(port, "POST", "/v1/instruction", R"({"instruction": "find the medical kit"})");
  ASSERT_EQ(r.status, 200) << r.body;
  json s = wait_status(port, [](const json& s) { return steps_of(s) > 5; });
  ASSERT_GT(steps_of(s), 5) << s.dump();

  ASSERT_EQ(http_request(port, "POST", "/v1/estop", R"({"reason": "hand in the way"})").status,
            200);
  r = http_request(port, "POST", "/v1/start", "");
  EXPECT_EQ(r.status, 400) << r.body;  // latched: reset first
  EXPECT_NE(r.body.find("latched"), std::string::npos) << r.body;
  // Braking to rest may take a few steps; at rest the steps stop.
  int last = -1;
  s = wait_status(port, [&](const json& s) {
    const bool still = steps_of(s) == last;
    last = steps_of(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    return still;
  });
  const json pinned = s["safety"]["pinned"];
  ASSERT_EQ(pinned.size(), 1u) << s["safety"].dump();
  EXPECT_EQ(pinned[0]["kind"], "estop");
  EXPECT_EQ(pinned[0]["reason"], "hand in the way");
  EXPECT_GE(pinned[0]["time_s"].get<double>(), 0.0);
  EXPECT_LE(pinned[0]["time_s"].get<double>(), s["episode_time_s"].get<double>());

  r = http_request(port, "POST", "/v1/reset", "");
  ASSERT_EQ(r.status, 200) << r.body;
  const json reply = json::parse(r.body);
  EXPECT_EQ(reply["estopped"], false);
  EXPECT_EQ(reply["held"], true);
  s = status_of(port);
  const int steps_at_reset = steps_of(s);
  EXPECT_EQ(s["state"], "held");
  EXPECT_EQ(s["safety"]["state"], "held");
  // 2.5 s: the issue saw 114 steps in that time.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  s = status_of(port);
  EXPECT_EQ(steps_of(s), steps_at_reset) << s.dump();
  EXPECT_EQ(s["state"], "held");
  EXPECT_EQ(s["safety"]["pinned"].size(), 1u);  // still there after the reset

  r = http_request(port, "POST", "/v1/start", "");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["state"], "running");
  s = wait_status(port, [&](const json& s) { return steps_of(s) > steps_at_reset + 5; });
  EXPECT_GT(steps_of(s), steps_at_reset + 5) << s.dump();

  // A new episode: the counters and pins start over; the session totals keep the e-stop.
  ASSERT_EQ(http_request(port, "POST", "/v1/episode", R"({"seed": 4})").status, 200);
  s = status_of(port);
  EXPECT_EQ(s["safety"]["counters"]["estop"], 0);
  EXPECT_TRUE(s["safety"]["pinned"].empty());
  EXPECT_EQ(s["safety"]["session_counters"]["estop"], 1);
  EXPECT_LT(s["episode_time_s"].get<double>(), 2.0);
}

}  // namespace
}  // namespace vla::serve::testing
