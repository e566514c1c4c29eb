// POST /v1/speed over a real Server and Session (the nav world, a tiny untrained policy): bad
// bodies are refused with the field named and change nothing; faster than real time an episode
// of 400 robot steps (8 s at 50 Hz) ends in well under 8 s of wall time, the history row says
// so (sim_time_s > wall_time_s), the status reports the switch and the speed-up, and switching
// it off brings the clock back to the wall's pace.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve_fixture.h"
#include "test_client.h"
#include "vla/serve/server.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

TEST(Speed, FasterThanRealTimeRunsAnEpisodeAheadOfTheWallClock) {
  constexpr int kMaxSteps = 400;
  SessionServer s("nav", [](runtime::RuntimeConfig& c) { c.robot.max_steps = kMaxSteps; });
  const std::string instruction = s.instruction();
  const int port = s.port;

  EXPECT_TRUE(status_of(port)["simulated"].get<bool>());
  for (const char* bad : {"{}", R"({"faster_than_real_time": "yes"})",
                          R"({"faster_than_real_time": true, "speed": 2})", "not json"}) {
    const HttpResult r = http_request(port, "POST", "/v1/speed", bad);
    EXPECT_EQ(r.status, 400) << bad << ": " << r.body;
  }
  EXPECT_FALSE(status_of(port)["executor"]["faster_than_real_time"].get<bool>());

  HttpResult r = http_request(port, "POST", "/v1/speed", R"({"faster_than_real_time": true})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(status_of(port)["executor"]["faster_than_real_time"].get<bool>());
  const auto wall0 = std::chrono::steady_clock::now();
  r = http_request(port, "POST", "/v1/instruction", json{{"instruction", instruction}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  json st;
  for (int i = 0; i < 600; ++i) {  // up to 30 s: a loaded machine
    st = status_of(port);
    if (st["state"] == "done") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  ASSERT_EQ(st["state"], "done") << st.dump(2);
  EXPECT_EQ(st["steps"], kMaxSteps);
  EXPECT_GT(st["executor"]["speedup"].get<double>(), 1.2) << st["executor"].dump();
  // 8 s of robot time; real time would take at least that (bounds loose: a loaded machine).
  EXPECT_LT(wall, 0.9 * kMaxSteps / 50.0) << "took " << wall << " s";

  json rows;
  for (int i = 0; i < 100 && rows.empty(); ++i) {
    rows = json::parse(http_request(port, "GET", "/v1/episodes").body)["episodes"];
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_GT(rows[0]["sim_time_s"].get<double>(), rows[0]["wall_time_s"].get<double>())
      << rows[0].dump();

  // Off again, the next episode's clock keeps the wall's pace.
  r = http_request(port, "POST", "/v1/speed", R"({"faster_than_real_time": false})");
  ASSERT_EQ(r.status, 200) << r.body;
  http_request(port, "POST", "/v1/episode", json{{"instruction", instruction}}.dump());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  st = status_of(port);
  EXPECT_FALSE(st["executor"]["faster_than_real_time"].get<bool>());
  EXPECT_LT(st["executor"]["speedup"].get<double>(), 1.2) << st["executor"].dump();
  s.server->stop();
}

}  // namespace
}  // namespace vla::serve::testing
