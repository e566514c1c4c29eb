// The teleop endpoints (serve/teleop_routes.h) over a real Server and Session: the nav SimRobot
// driven by a runtime::TeleopSource, a runtime::SessionRecorder attached as `vla serve --teleop`
// attaches it. Commands move the robot in the commanded direction; every malformed body answers
// 400 with a reason and the server keeps serving; start → keep writes an episode that
// GET /v1/record/episode reads back from disk with the instruction and sample count; a discard
// afterwards leaves it intact. A policy server answers 404 on these endpoints.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "test_client.h"
#include "tests/support/temp_dir.h"
#include "vla/runtime/session.h"
#include "vla/runtime/session_recorder.h"
#include "vla/runtime/teleop_source.h"
#include "vla/serve/server.h"
#include "vla/sim/world.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

// The tests' polls, every 40 ms.
constexpr std::chrono::milliseconds kPoll(40);

struct TeleopServer {
  std::shared_ptr<runtime::TeleopSource> teleop;
  std::shared_ptr<runtime::Session> session;
  std::unique_ptr<Server> server;
  std::filesystem::path dir;
  int port = 0;

  explicit TeleopServer(const std::string& name) {
    runtime::RuntimeConfig config;
    config.world = "nav";
    config.seed = 2;
    config.target = "ball";
    config.frame_hz = 20;
    config.robot.image_width = 32;
    config.robot.image_height = 32;
    config.scheduler.blend = "none";
    config.executor.refresh_interval_s = 0.04;
    runtime::TeleopConfig tc;
    tc.deadman_s = 0.5;
    teleop = std::make_shared<runtime::TeleopSource>(config.sim_world(), tc);
    session = runtime::make_sim_session(config, teleop);
    runtime::RecorderSpec spec;
    dir = spec.dir = vla::testing::fresh_path(name);
    spec.env_args = {{"env_name", "nav"}};
    spec.action_interface = "twist";
    spec.action_dim = 2;
    auto recorder = std::make_shared<runtime::SessionRecorder>(spec);
    runtime::attach_recorder(*session, recorder);
    teleop->set_recorder(recorder);
    ServerConfig sc;
    sc.port = 0;
    server = std::make_unique<Server>(sc, teleop, session);
    server->start();
    port = server->port();
  }
  ~TeleopServer() {
    server->stop();
    server.reset();
    session.reset();
  }
  HttpResult post(const std::string& target, const std::string& body) const {
    return http_request(port, "POST", target, body);
  }
  json get(const std::string& target) const {
    const HttpResult r = http_request(port, "GET", target);
    EXPECT_EQ(r.status, 200) << target << ": " << r.body;
    return json::parse(r.body, nullptr, /*allow_exceptions=*/false);
  }
};

// x, y, yaw of the nav robot (its state starts x, y, yaw).
std::vector<double> pose(const TeleopServer& s) {
  const json st = s.get("/v1/status");
  const auto state = st["robot"]["state"].get<std::vector<double>>();
  return {state.at(0), state.at(1), state.at(2)};
}

TEST(TeleopEndpoints, CommandsDriveTheRobotForward) {
  TeleopServer s("teleop_drive");
  const json space = s.get("/v1/teleop");
  EXPECT_EQ(space["interface"], "twist");
  EXPECT_EQ(space["names"], json::array({"v", "omega"}));
  const std::vector<double> p0 = pose(s);
  // Keep commanding well within the dead man, as the page does every 50 ms.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  while (std::chrono::steady_clock::now() < until) {
    const HttpResult r = s.post("/v1/teleop/command", R"({"values": [0.4, 0.0]})");
    ASSERT_EQ(r.status, 200) << r.body;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::vector<double> p1 = pose(s);
  const double forward = (p1[0] - p0[0]) * std::cos(p0[2]) + (p1[1] - p0[1]) * std::sin(p0[2]);
  EXPECT_GT(forward, 0.2) << "the robot should have driven ~0.5 m along its heading";
  EXPECT_EQ(s.get("/v1/status")["instruction"], "teleoperated by a person");
  // Released: it comes to rest (the dead man or the release, not the stale timeout).
  ASSERT_EQ(s.post("/v1/teleop/command", R"({"release": true})").status, 200);
  EXPECT_TRUE(eventually(
      [&] {
        const json v = s.get("/v1/status")["robot"]["velocity"];
        return std::abs(v[0].get<double>()) < 1e-3;
      },
      5.0, kPoll));
}

TEST(TeleopEndpoints, MalformedCommandsAnswer400AndChangeNothing) {
  TeleopServer s("teleop_bad");
  ASSERT_EQ(s.post("/v1/teleop/command", R"({"values": [0.1, 0.2]})").status, 200);
  const struct {
    const char* body;
    const char* says;
  } cases[] = {
      {"not json", "JSON"},
      {R"([0.1, 0.2])", "object"},
      {R"({"values": [0.1]})", "2 values"},
      {R"({"values": [0.1, 0.2, 0.3]})", "2 values"},
      {R"({"values": ["fast", 0]})", "numbers"},
      {R"({"values": [null, 0]})", "numbers"},
      {R"({"values": [NaN, 0]})", "JSON"},
      {R"({"values": [1e999, 0]})", "values"},
      {R"({"values": [9, 0]})", "outside"},
      {R"({"values": [0, -40]})", "omega"},
      {R"({"values": 0.1})", "array"},
      {R"({"valuez": [0, 0]})", "valuez"},
      {R"({"release": "yes"})", "boolean"},
  };
  for (const auto& c : cases) {
    const HttpResult r = s.post("/v1/teleop/command", c.body);
    EXPECT_EQ(r.status, 400) << c.body << " → " << r.body;
    EXPECT_NE(r.body.find(c.says), std::string::npos) << c.body << " → " << r.body;
  }
  const json st = s.get("/v1/teleop");
  EXPECT_EQ(st["command"], json::array({0.1, 0.2}));  // the last good one stays
  EXPECT_EQ(st["commands"], 1);
  const struct {
    const char* body;
    const char* says;
  } record_cases[] = {
      {R"({"op": "rewind"})", "one of"},
      {R"({})", "one of"},
      {R"({"op": "start"})", "instruction"},
      {R"({"op": "start", "instruction": ""})", "instruction"},
      {R"({"op": "keep"})", "nothing recorded"},
      {R"({"op": "stop"})", "not recording"},
      {R"({"op": "stop", "instruction": "x"})", "goes with op"},
      {R"({"op": 3})", "op"},
  };
  for (const auto& c : record_cases) {
    const HttpResult r = s.post("/v1/record", c.body);
    EXPECT_EQ(r.status, 400) << c.body << " → " << r.body;
    EXPECT_NE(r.body.find(c.says), std::string::npos) << c.body << " → " << r.body;
  }
  EXPECT_EQ(http_request(s.port, "GET", "/v1/record/episode?index=0").status, 404);
  EXPECT_EQ(http_request(s.port, "GET", "/v1/record/episode?index=x").status, 404);
  EXPECT_EQ(http_request(s.port, "GET", "/healthz").status, 200);  // still serving
}

TEST(TeleopEndpoints, RecordKeepReadsBackAndALaterDiscardLeavesItIntact) {
  TeleopServer s("teleop_record");
  HttpResult r = s.post("/v1/record", R"({"op": "start", "instruction": "drive to the ball"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(s.get("/v1/status")["instruction"], "drive to the ball");
  EXPECT_EQ(s.post("/v1/record", R"({"op": "start", "instruction": "again"})").status, 400);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1200);
  while (std::chrono::steady_clock::now() < until) {
    ASSERT_EQ(s.post("/v1/teleop/command", R"({"values": [0.3, 0.5]})").status, 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(s.post("/v1/record", R"({"op": "stop"})").status, 200);
  json st = s.get("/v1/record");
  EXPECT_EQ(st["state"], "stopped");
  const int samples = st["samples"];
  EXPECT_GT(samples, 30);  // ~1.2 s at 50 Hz
  EXPECT_GT(st["rate_hz"].get<double>(), 0.0);
  std::printf("recorded %d samples at %.2f samples/s; control loop %.2f Hz (target %.0f)\n",
              samples, st["rate_hz"].get<double>(), st["control_rate_hz"].get<double>(),
              st["control_hz"].get<double>());
  r = s.post("/v1/record", R"({"op": "keep"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["episode"], 0);

  json e = s.get("/v1/record/episode?index=0");
  EXPECT_EQ(e["instruction"], "drive to the ball");
  EXPECT_EQ(e["samples"], samples);
  EXPECT_EQ(e["frames"], samples);
  EXPECT_EQ(e["action_interface"], "twist");
  // What reached the robot: a forward speed that ramps up to the command and a left turn.
  const auto actions = e["actions"].get<std::vector<std::vector<double>>>();
  ASSERT_EQ(actions.size(), static_cast<std::size_t>(samples));
  EXPECT_GT(actions.back()[0], 0.2);
  EXPECT_LE(actions.back()[0], 0.3 + 1e-9);
  EXPECT_GT(actions.back()[1], 0.2);

  ASSERT_EQ(s.post("/v1/record", R"({"op": "start", "instruction": "a bad take"})").status, 200);
  ASSERT_TRUE(
      eventually([&] { return s.get("/v1/record")["samples"].get<int>() > 5; }, 5.0, kPoll));
  ASSERT_EQ(s.post("/v1/record", R"({"op": "discard"})").status, 200);
  st = s.get("/v1/record");
  EXPECT_EQ(st["state"], "idle");
  EXPECT_EQ(st["dataset_episodes"], 1);
  EXPECT_EQ(st["episodes_kept"], 1);
  e = s.get("/v1/record/episode?index=0");
  EXPECT_EQ(e["instruction"], "drive to the ball");
  EXPECT_EQ(e["samples"], samples);
}

// A server whose source is not a TeleopSource: the endpoints exist and say why they cannot
// serve.
class ZeroSource : public runtime::ActionSource {
 public:
  runtime::ActionSourceInfo info() const override {
    runtime::ActionSourceInfo i;
    i.head = "zero";
    i.horizon = 2;
    i.action_dim = 2;
    return i;
  }
  runtime::ActionReply infer(const runtime::ActionRequest& r) override {
    runtime::ActionReply reply;
    reply.sequence = r.sequence;
    reply.actions.assign(2, {0.0, 0.0});
    return reply;
  }
};

TEST(TeleopEndpoints, APolicyServerAnswers404) {
  runtime::RuntimeConfig config;
  config.world = "nav";
  config.target = "ball";
  config.robot.image_width = 32;
  config.robot.image_height = 32;
  auto source = std::make_shared<ZeroSource>();
  std::shared_ptr<runtime::Session> session = runtime::make_sim_session(config, source);
  ServerConfig sc;
  sc.port = 0;
  Server server(sc, source, session);
  server.start();
  for (const auto& [method, target] :
       std::vector<std::pair<std::string, std::string>>{{"GET", "/v1/teleop"},
                                                        {"POST", "/v1/teleop/command"},
                                                        {"GET", "/v1/record"},
                                                        {"POST", "/v1/record"}}) {
    const HttpResult r = http_request(server.port(), method, target, R"({"values": [0, 0]})");
    EXPECT_EQ(r.status, 404) << method << " " << target;
    EXPECT_NE(r.body.find("--teleop"), std::string::npos) << r.body;
  }
  server.stop();
}

}  // namespace
}  // namespace vla::serve::testing
