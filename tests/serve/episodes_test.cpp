// GET /v1/episodes over a real Server and Session (the nav world, a tiny untrained policy;
// not the tabletop: there POST /v1/episode crashes in OSMesa rendering, a separate bug):
// one row per finished episode, oldest first, with the outcome the session reports and its
// reason — the step budget's timeout (the robot ends it), an e-stop and a user's reset (a new
// episode cuts a started one short) — no row for an episode that never started, no duplicate
// when the robot's end and the reset coincide; the success rate over the rows. And GET /v1/info's
// model card fields.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "serve_fixture.h"
#include "test_client.h"
#include "vla/serve/server.h"
#include "world_policy.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

TEST(EpisodeHistory, RowsCarryTheOutcomeAndReasonOfEachFinishedEpisode) {
  constexpr int kMaxSteps = 40;  // 0.8 s at the robot's 50 Hz
  const std::string readme = "# tiny nav policy\nuntrained, for tests\n";
  { std::ofstream(world_policy_dir("nav") / "README.md") << readme; }
  SessionServer s("nav", [](runtime::RuntimeConfig& c) { c.robot.max_steps = kMaxSteps; });
  const std::shared_ptr<runtime::ActionSource>& source = s.source;
  const runtime::RuntimeConfig& config = s.config;
  const std::string instruction = s.instruction();
  const int port = s.port;

  json list = get_json(port, "/v1/episodes");
  EXPECT_EQ(list["episodes"].size(), 0u);
  EXPECT_EQ(list["total"], 0);

  // Episode 1 runs out of steps: the robot ends it, "timeout".
  post_json(port, "/v1/instruction", {{"instruction", instruction}});
  ASSERT_TRUE(eventually([&] { return get_json(port, "/v1/status")["state"] == "done"; }, 30.0));
  ASSERT_TRUE(
      eventually([&] { return get_json(port, "/v1/episodes")["episodes"].size() == 1u; }, 5.0));
  post_json(port, "/v1/episode",
            json::object());  // the reset after it: no second row for episode 1

  // Episode 2 is e-stopped, then replaced: "estop" with the operator's reason.
  post_json(port, "/v1/instruction", {{"instruction", instruction}});
  post_json(port, "/v1/estop", {{"reason", "test e-stop"}});
  post_json(port, "/v1/episode", json::object());
  // Episode 3 never gets an instruction: no row. Episode 4 is reset by the user mid-way.
  post_json(port, "/v1/reset", json::object());
  post_json(port, "/v1/episode", json::object());
  post_json(port, "/v1/instruction", {{"instruction", instruction}});
  post_json(port, "/v1/episode", json::object());

  list = get_json(port, "/v1/episodes");
  const json& rows = list["episodes"];
  ASSERT_EQ(rows.size(), 3u) << list.dump(2);
  EXPECT_EQ(list["total"], 3);
  EXPECT_EQ(list["successes"], 0);
  EXPECT_DOUBLE_EQ(list["success_rate"].get<double>(), 0.0);

  EXPECT_EQ(rows[0]["episode"], 1);
  EXPECT_EQ(rows[0]["seed"], 3);
  EXPECT_EQ(rows[0]["target"], config.target);
  EXPECT_EQ(rows[0]["instruction"], instruction);
  EXPECT_EQ(rows[0]["outcome"], "timeout");
  EXPECT_NE(rows[0]["reason"].get<std::string>().find("step budget"), std::string::npos);
  EXPECT_EQ(rows[0]["steps"], kMaxSteps);
  EXPECT_EQ(rows[0]["success"], false);
  EXPECT_GT(rows[0]["sim_time_s"].get<double>(), 0.0);
  EXPECT_GT(rows[0]["wall_time_s"].get<double>(), 0.0);

  EXPECT_EQ(rows[1]["episode"], 2);
  EXPECT_EQ(rows[1]["seed"], 4);
  EXPECT_EQ(rows[1]["outcome"], "estop");
  EXPECT_NE(rows[1]["reason"].get<std::string>().find("test e-stop"), std::string::npos);

  EXPECT_EQ(rows[2]["episode"], 4);
  EXPECT_EQ(rows[2]["outcome"], "reset");
  EXPECT_NE(rows[2]["reason"].get<std::string>().find("user"), std::string::npos);

  // /v1/info: the model card's fields.
  const json info = get_json(port, "/v1/info");
  EXPECT_EQ(info["head"], source->info().head);
  EXPECT_EQ(info["action_horizon"], source->info().horizon);
  EXPECT_EQ(info["action_dim"], source->info().action_dim);
  EXPECT_GT(info["parameters"].get<std::int64_t>(), 1000);
  EXPECT_EQ(info["readme"], readme) << "the checkpoint folder's README.md";
  EXPECT_EQ(info["recipe"], "") << "not a RUN/checkpoints/step_N folder: no run config";

  s.server->stop();
}

}  // namespace
}  // namespace vla::serve::testing
