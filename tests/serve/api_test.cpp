// The REST API end to end: a real Server over a real runtime::Session (SimRobot + a tiny
// untrained Policy loaded from a checkpoint), driven by the test's own Beast client. Every
// endpoint, then malformed inputs — each answered with the right error while a concurrent
// well-formed client keeps getting actions.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve_fixture.h"
#include "test_client.h"
#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/serve/base64.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

std::string act_body(int shade = 0, const std::string& instruction = "find the medical kit") {
  return json{
      {"images", {{"front", png_base64(32, 32, shade)}}}, {"instruction", instruction}, {"seed", 1}}
      .dump();
}

class ApiTest : public ::testing::Test {
 protected:
  void SetUp() override { f_ = start_server(); }
  int port() const { return f_->port; }
  std::unique_ptr<ServeFixture> f_;
};

TEST_F(ApiTest, HealthMetricsInfoAndUi) {
  EXPECT_EQ(body_json(http_request(port(), "GET", "/healthz"))["status"], "ok");
  const HttpResult info = http_request(port(), "GET", "/v1/info");
  ASSERT_EQ(info.status, 200);
  EXPECT_EQ(body_json(info)["action_horizon"], 4);
  EXPECT_EQ(body_json(info)["cameras"], json::array({"front"}));
  const HttpResult page = http_request(port(), "GET", "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.headers.at("content-type"), "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("<canvas id=\"map\""), std::string::npos);
  EXPECT_NE(page.headers.at("content-security-policy").find("default-src 'self'"),
            std::string::npos);
  EXPECT_EQ(http_request(port(), "GET", "/app.js").status, 200);
  http_request(port(), "GET", "/healthz");
  const HttpResult metrics = http_request(port(), "GET", "/metrics");
  EXPECT_EQ(metrics.status, 200);
  EXPECT_NE(metrics.body.find(R"(vla_http_requests_total{route="/healthz",code="200"})"),
            std::string::npos);
  EXPECT_NE(metrics.body.find("vla_session_loop_rate_hz"), std::string::npos);
}

TEST_F(ApiTest, ActReturnsAChunkForPngAndJpeg) {
  const HttpResult r = http_request(port(), "POST", "/v1/act", act_body());
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_json(r);
  ASSERT_EQ(j["actions"].size(), 4u);
  EXPECT_EQ(j["actions"][0].size(), 2u);
  EXPECT_EQ(j["horizon"], 4);
  // Same observation and seed → same actions (stateless for the client).
  EXPECT_EQ(body_json(http_request(port(), "POST", "/v1/act", act_body()))["actions"],
            j["actions"]);

  Image rgb(40, 30, 3);
  const json jpeg = {{"images", {{"front", base64_encode(encode_jpeg(rgb))}}},
                     {"instruction", "go to the red ball"},
                     {"sequence", 5}};
  const HttpResult rj = http_request(port(), "POST", "/v1/act", jpeg.dump());
  ASSERT_EQ(rj.status, 200) << rj.body;
  EXPECT_EQ(body_json(rj)["sequence"], 5);
}

// Think before acting through the API: the reply carries the answer; sent back, it is acted on.
TEST_F(ApiTest, ActThinksWhenAskedAndActsOnASentAnswer) {
  json body = json::parse(act_body());
  body["think"] = true;
  const HttpResult r = http_request(port(), "POST", "/v1/act", body.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const json fresh = body_json(r);
  EXPECT_TRUE(fresh.value("thought_fresh", false)) << r.body;
  body["thought"] = "Task: go to the medical kit";
  const json cached = body_json(http_request(port(), "POST", "/v1/act", body.dump()));
  EXPECT_EQ(cached["thought"], "Task: go to the medical kit");
  EXPECT_FALSE(cached["thought_fresh"].get<bool>());
  body["instruction"] = "find the medical kit Task: go to the medical kit";
  body.erase("think");
  body.erase("thought");
  EXPECT_EQ(body_json(http_request(port(), "POST", "/v1/act", body.dump()))["actions"],
            cached["actions"]);
  body["think"] = "yes";
  const HttpResult bad = http_request(port(), "POST", "/v1/act", body.dump());
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.body.find("'think' must be true or false"), std::string::npos) << bad.body;
  body["think"] = false;
  body["thought"] = "Rewritten: go";
  EXPECT_EQ(http_request(port(), "POST", "/v1/act", body.dump()).status, 400);
}

TEST_F(ApiTest, SessionEndpointsDriveTheEpisode) {
  EXPECT_EQ(body_json(http_request(port(), "GET", "/v1/status"))["state"], "idle");
  const json scene = body_json(http_request(port(), "GET", "/v1/scene"));
  EXPECT_EQ(scene["target"], "medkit");
  EXPECT_TRUE(scene["room"]["bounds"].contains("x0"));
  EXPECT_TRUE(scene["pose"].contains("yaw"));

  const HttpResult set =
      http_request(port(), "POST", "/v1/instruction", R"({"instruction": "find the medical kit"})");
  ASSERT_EQ(set.status, 200) << set.body;
  json s = wait_status(port(), [](const json& s) { return s["steps"].get<int>() > 5; });
  EXPECT_GT(s["steps"].get<int>(), 5) << s.dump();
  EXPECT_EQ(s["instruction"], "find the medical kit");

  ASSERT_EQ(http_request(port(), "POST", "/v1/estop", R"({"reason": "test stop"})").status, 200);
  s = body_json(http_request(port(), "GET", "/v1/status"));
  EXPECT_TRUE(s["safety"]["latched"].get<bool>());
  EXPECT_EQ(s["state"], "estopped");
  ASSERT_EQ(http_request(port(), "POST", "/v1/reset", "").status, 200);
  EXPECT_FALSE(
      body_json(http_request(port(), "GET", "/v1/status"))["safety"]["latched"].get<bool>());

  const HttpResult ep =
      http_request(port(), "POST", "/v1/episode", R"({"seed": 11, "target": "ball"})");
  ASSERT_EQ(ep.status, 200) << ep.body;
  s = body_json(http_request(port(), "GET", "/v1/status"));
  EXPECT_EQ(s["episode"], 2);
  EXPECT_EQ(s["seed"], 11);
  EXPECT_EQ(s["target"], "ball");
  EXPECT_EQ(s["state"], "idle");
}

TEST_F(ApiTest, CameraWebSocketStreamsChangingJpegFrames) {
  ASSERT_EQ(http_request(port(), "POST", "/v1/instruction", R"({"instruction": "go to the ball"})")
                .status,
            200);
  WsClient camera(port(), "/v1/camera");
  std::vector<std::string> frames;
  for (int i = 0; i < 8; ++i) frames.push_back(camera.read().data);
  for (const auto& f : frames) {
    ASSERT_GE(f.size(), 4u);
    EXPECT_EQ(static_cast<unsigned char>(f[0]), 0xFF);  // JPEG SOI
    EXPECT_EQ(static_cast<unsigned char>(f[1]), 0xD8);
  }
  const Image first = decode_jpeg(frames.front());
  EXPECT_EQ(first.width, 128);
  // The robot moves (or at least the frame ids advance): not every frame is the same picture.
  bool changed = false;
  for (const auto& f : frames) changed = changed || f != frames.front();
  EXPECT_TRUE(changed);
}

TEST_F(ApiTest, MalformedInputsGetClearErrorsWhileAWellFormedClientKeepsGettingActions) {
  std::atomic<bool> stop{false};
  std::atomic<int> good{0}, bad{0};
  std::thread client([&] {
    while (!stop.load()) {
      const HttpResult r = http_request(port(), "POST", "/v1/act", act_body(good.load() % 7));
      (r.status == 200 && body_json(r)["actions"].size() == 4u ? good : bad)++;
    }
  });

  struct Case {
    std::string name, target, body;
    int status;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"invalid JSON", "/v1/act", "{\"images\": ", 400, "not valid JSON"},
      {"not an object", "/v1/act", "[1,2,3]", 400, "must be a JSON object"},
      {"unknown field", "/v1/act",
       json{{"images", {{"front", png_base64()}}}, {"instruction", "go"}, {"speed", 3}}.dump(), 400,
       "unknown field 'speed'"},
      {"non-UTF-8 instruction", "/v1/instruction", "{\"instruction\": \"go \xff\xfe\"}", 400,
       "UTF-8"},
      {"empty instruction", "/v1/instruction", R"({"instruction": ""})", 400, "must not be empty"},
      {"missing camera", "/v1/act", R"({"images": {}, "instruction": "go"})", 400,
       "camera 'front' is missing"},
      {"unknown camera", "/v1/act",
       json{{"images", {{"front", png_base64()}, {"rear", png_base64()}}}, {"instruction", "go"}}
           .dump(),
       400, "camera 'rear' is not read"},
      {"bad base64", "/v1/act", R"({"images": {"front": "***"}, "instruction": "go"})", 400,
       "not base64"},
      {"not an image", "/v1/act",
       json{{"images", {{"front", base64_encode("GIF89a not really")}}}, {"instruction", "go"}}
           .dump(),
       400, "not a PNG or JPEG"},
      {"truncated PNG", "/v1/act",
       json{{"images", {{"front", base64_encode(encode_png(Image(16, 16, 3)).substr(0, 40))}}},
            {"instruction", "go"}}
           .dump(),
       400, "images.front"},
      {"wrong state length", "/v1/act",
       json{{"images", {{"front", png_base64()}}}, {"instruction", "go"}, {"state", {1, 2, 3}}}
           .dump(),
       400, "this policy reads no state"},
      {"unknown field (instruction)", "/v1/instruction", R"({"instruction": "go", "x": 1})", 400,
       "unknown field 'x'"},
      {"unknown field (episode)", "/v1/episode", R"({"seeed": 1})", 400, "unknown field 'seeed'"},
  };
  for (const Case& c : cases) {
    const HttpResult r = http_request(port(), "POST", c.target, c.body);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.body;
    EXPECT_NE(error_of(r).find(c.message), std::string::npos) << c.name << ": " << r.body;
    EXPECT_EQ(r.headers.at("content-type"), "application/json") << c.name;
  }
  EXPECT_EQ(http_request(port(), "GET", "/v1/act").status, 405);
  EXPECT_EQ(http_request(port(), "GET", "/v1/nothing").status, 404);

  // 50 MB: refused from the Content-Length, before the body is read (only 64 KB are sent).
  const std::string head =
      "POST /v1/act HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Content-Length: 52428800\r\n\r\n";
  const HttpResult big = raw_exchange(port(), head + std::string(64 << 10, 'x'));
  EXPECT_EQ(big.status, 413);
  EXPECT_NE(error_of(big).find("exceeds the limit"), std::string::npos) << big.body;

  const HttpResult garbage = raw_exchange(port(), "NOT HTTP AT ALL\r\n\r\n");
  EXPECT_EQ(garbage.status, 400);

  // The well-formed client was served throughout.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (good.load() < 3 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop = true;
  client.join();
  EXPECT_GE(good.load(), 3);
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(http_request(port(), "GET", "/healthz").status, 200);
}

TEST(ApiAccess, TokenAndOriginAreEnforced) {
  ServerConfig config;
  config.token = "s3cret-token";
  auto f = start_server(config, /*with_session=*/true);
  const int port = f->port;
  EXPECT_EQ(http_request(port, "GET", "/healthz").status, 200);  // open
  EXPECT_EQ(http_request(port, "GET", "/").status, 200);         // the UI asks for the token
  EXPECT_EQ(http_request(port, "POST", "/v1/estop", "{}").status, 401);
  EXPECT_EQ(
      http_request(port, "POST", "/v1/estop", "{}", {{"Authorization", "Bearer nope"}}).status,
      403);
  EXPECT_EQ(
      http_request(port, "POST", "/v1/estop", "{}", {{"Authorization", "Bearer s3cret-token"}})
          .status,
      200);
  EXPECT_EQ(http_request(port, "GET", "/v1/status").status, 401);
  EXPECT_EQ(websocket_upgrade_status(port, "/v1/policy"), 401);
  EXPECT_EQ(websocket_upgrade_status(port, "/v1/policy?token=s3cret-token"), 101);
  // A page from another origin cannot drive the robot, even with the token.
  EXPECT_EQ(
      http_request(port, "POST", "/v1/reset", "{}",
                   {{"Authorization", "Bearer s3cret-token"}, {"Origin", "http://evil.example"}})
          .status,
      403);
  EXPECT_EQ(websocket_upgrade_status(port, "/v1/camera?token=s3cret-token",
                                     {{"Origin", "http://evil.example"}}),
            403);
  EXPECT_EQ(websocket_upgrade_status(port, "/v1/camera?token=s3cret-token",
                                     {{"Origin", "http://127.0.0.1:" + std::to_string(port)}}),
            101);
}

TEST(ApiLimits, SlowOversizedAndExcessConnectionsAreRefused) {
  ServerConfig config;
  config.read_timeout_s = 0.5;
  config.idle_timeout_s = 0.5;
  config.max_connections = 2;
  auto f = start_server(config, /*with_session=*/false);
  // A body that never arrives: the connection is dropped once the read timeout passes.
  EXPECT_THROW(
      raw_exchange(f->port,
                   "POST /v1/act HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 100\r\n\r\n{"),
      std::exception);
  // A 20 KB header: 431.
  const HttpResult fat = raw_exchange(
      f->port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Pad: " + std::string(20 << 10, 'a') +
                   "\r\n\r\n");
  EXPECT_EQ(fat.status, 431);
  // Two open WebSockets fill the connection budget; the next connection gets 503. (The
  // connections above free their slots asynchronously: retry opening for a while.)
  const auto open = [&] {
    for (int i = 0;; ++i) {
      try {
        auto ws = std::make_unique<WsClient>(f->port, "/v1/policy");
        ws->read();  // metadata
        return ws;
      } catch (const std::exception&) {
        if (i > 100) throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  };
  auto a = open();
  auto b = open();
  EXPECT_EQ(http_request(f->port, "GET", "/healthz").status, 503);
  a->close();
  b->close();
}

TEST(ApiAccess, RefusesToStartOnAllInterfacesWithoutAToken) {
  ServerConfig config;
  config.host = "0.0.0.0";
  EXPECT_THROW(start_server(config, /*with_session=*/false), Error);
}

}  // namespace
}  // namespace vla::serve::testing
