// `vla serve --task <world>` end to end over HTTP for worlds other than nav: a real Server over a
// real Session of the world's SimRobot, driven by a tiny untrained policy of the world's shape
// (world_policy.h). The probe world (test-only, VLA_TEST_WORLDS) and the tabletop arm: steps
// advance, /v1/scene is the world descriptor's scene (its name, objects, the arm's links) with the
// world's cameras, and every camera the world declares comes over GET /v1/camera and the camera
// WebSocket (?name=) at the size the scene declares; unknown cameras are 404s naming the others.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve_fixture.h"
#include "test_client.h"
#include "vla/core/image.h"
#include "vla/runtime/session.h"
#include "vla/runtime/sim_robot.h"
#include "vla/serve/server.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"

namespace vla::serve::testing {
namespace {

using json = nlohmann::json;

// `width` × `height`: every camera's render size (0: SimRobotConfig's default).
std::unique_ptr<SessionServer> start_world(const std::string& world, int width = 0, int height = 0,
                                           std::vector<std::string> extra_cameras = {}) {
  return std::make_unique<SessionServer>(world, [&](runtime::RuntimeConfig& c) {
    if (width > 0) c.robot.image_width = width;
    if (height > 0) c.robot.image_height = height;
    c.robot.extra_cameras = std::move(extra_cameras);
  });
}

// A camera's newest JPEG over REST, waiting for its first frame (503 until then).
HttpResult fetch_camera(int port, const std::string& name) {
  HttpResult r;
  const std::string target = name.empty() ? "/v1/camera" : "/v1/camera?name=" + name;
  eventually(
      [&] {
        r = http_request(port, "GET", target);
        return r.status != 503;
      },
      10.0);
  return r;
}

// Spread of the pixel values: a blank (one-colour) picture has none.
int value_range(const Image& image) {
  int lo = 255, hi = 0;
  for (std::uint8_t v : image.pixels) {
    lo = std::min<int>(lo, v);
    hi = std::max<int>(hi, v);
  }
  return hi - lo;
}

// The world's cameras in its order: the non-optional ones and the optional ones asked for.
std::vector<std::string> declared_cameras(const std::string& world,
                                          const std::vector<std::string>& extra) {
  std::vector<std::string> names;
  for (const sim::CameraFeature& c : sim::find_world(world).features().cameras) {
    if (!c.optional || std::find(extra.begin(), extra.end(), c.name) != extra.end()) {
      names.push_back(c.name);
    }
  }
  return names;
}

// What every world must show: steps advance under the policy, the scene is the world's, each
// declared camera is served at its declared size.
void check_world(const std::string& world, SessionServer& w) {
  const int port = w.server->port();
  const sim::World& descriptor = sim::find_world(world);

  // The scene is the descriptor's: same world name, objects and arm links as a SimRobot of the
  // same episode built here, independently of the server.
  const runtime::SimRobot reference(descriptor, w.config.robot, w.config.seed, w.config.target);
  const json expected = reference.scene();
  const json scene = body_json(http_request(port, "GET", "/v1/scene"));
  ASSERT_TRUE(scene.is_object()) << scene;
  EXPECT_EQ(scene["world"], world);
  EXPECT_EQ(scene["world"], expected["world"]);
  ASSERT_EQ(scene["objects"].size(), expected["objects"].size()) << scene.dump();
  for (std::size_t i = 0; i < expected["objects"].size(); ++i) {
    EXPECT_EQ(scene["objects"][i]["name"], expected["objects"][i]["name"]);
  }
  EXPECT_EQ(scene.value("links", json::array()).size(),
            expected.value("links", json::array()).size());

  // The world's cameras, in its order, the policy's input marked, at the robot's render size.
  const std::vector<std::string> names = declared_cameras(world, w.config.robot.extra_cameras);
  ASSERT_EQ(scene["cameras"].size(), names.size()) << scene["cameras"].dump();
  const std::vector<std::string> policy_cameras = w.source->info().cameras;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const json& c = scene["cameras"][i];
    EXPECT_EQ(c["name"], names[i]);
    EXPECT_EQ(c["width"], w.config.robot.image_width);
    EXPECT_EQ(c["height"], w.config.robot.image_height);
    EXPECT_EQ(c["policy_input"], names[i] == policy_cameras.front()) << c.dump();
  }

  ASSERT_EQ(
      http_request(
          port, "POST", "/v1/instruction",
          json{{"instruction",
                descriptor.instructions(w.config.target, sim::InstructionSplit::kTrain).front()}}
              .dump())
          .status,
      200);
  int steps = 0;
  ASSERT_TRUE(eventually(
      [&] {
        steps = body_json(http_request(port, "GET", "/v1/status")).value("steps", 0);
        return steps >= 5;
      },
      30.0))
      << "steps stayed at " << steps;
  EXPECT_TRUE(eventually(
      [&] { return body_json(http_request(port, "GET", "/v1/status")).value("steps", 0) > steps; },
      30.0));

  // Every declared camera, over REST and over the WebSocket, at the declared size, not blank.
  std::map<std::string, std::string> pictures;
  for (const json& c : scene["cameras"]) {
    const std::string name = c["name"];
    const HttpResult r = fetch_camera(port, name);
    ASSERT_EQ(r.status, 200) << name << ": " << r.body;
    EXPECT_EQ(r.headers.at("content-type"), "image/jpeg");
    const Image image = decode_jpeg(r.body, name);
    EXPECT_EQ(image.width, c["width"].get<int>()) << name;
    EXPECT_EQ(image.height, c["height"].get<int>()) << name;
    EXPECT_GT(value_range(image), 40) << name << " is blank";
    pictures[name] = r.body;

    WsClient socket(port, "/v1/camera?name=" + name);
    const WsFrame frame = socket.read();
    EXPECT_TRUE(frame.binary);
    const Image streamed = decode_jpeg(frame.data, name + " (WebSocket)");
    EXPECT_EQ(streamed.width, image.width) << name;
    EXPECT_EQ(streamed.height, image.height) << name;
  }

  // No name: the policy's camera, the same picture as asking for it by name (same frame id).
  bool same_frame = false;
  for (int i = 0; i < 50 && !same_frame; ++i) {
    const HttpResult plain = fetch_camera(port, "");
    const HttpResult named = fetch_camera(port, policy_cameras.front());
    if (plain.headers.at("x-frame-id") != named.headers.at("x-frame-id")) continue;
    same_frame = true;
    EXPECT_EQ(plain.body, named.body);
  }
  EXPECT_TRUE(same_frame) << "never caught both requests on one frame";

  // A camera the world does not have: 404 naming the ones it has, over REST and WebSocket.
  const HttpResult missing = http_request(port, "GET", "/v1/camera?name=periscope");
  EXPECT_EQ(missing.status, 404);
  EXPECT_NE(missing.body.find("periscope"), std::string::npos) << missing.body;
  EXPECT_NE(missing.body.find(names.front()), std::string::npos) << missing.body;
  EXPECT_EQ(websocket_upgrade_status(port, "/v1/camera?name=periscope"), 404);
}

TEST(WorldServe, ProbeWorldStepsServesItsSceneAndItsCamera) {
  const std::vector<std::string> worlds = sim::world_names();
  if (std::find(worlds.begin(), worlds.end(), "probe") == worlds.end()) {
    GTEST_SKIP() << "the probe world is built only with -DVLA_TEST_WORLDS=ON";
  }
  // Not square, so width and height cannot be swapped unnoticed.
  auto w = start_world("probe", 40, 24);
  check_world("probe", *w);
}

TEST(WorldServe, TabletopStepsServesTheArmAndBothCamerasAtTheWorldsSize) {
  auto w = start_world("tabletop");
  check_world("tabletop", *w);
  // The default render size is the world's own declared size.
  for (const sim::CameraFeature& c : sim::find_world("tabletop").features().cameras) {
    if (c.optional) continue;
    const Image image = decode_jpeg(fetch_camera(w->server->port(), c.name).body, c.name);
    EXPECT_EQ(image.width, c.width) << c.name;
    EXPECT_EQ(image.height, c.height) << c.name;
  }
  const json scene = body_json(http_request(w->server->port(), "GET", "/v1/scene"));
  EXPECT_GE(scene["links"].size(), 3u) << "the arm";
  // Two cameras, two pictures: overhead and front are different views.
  EXPECT_TRUE(fetch_camera(w->server->port(), "overhead").body !=
              fetch_camera(w->server->port(), "front").body)
      << "GET /v1/camera?name=overhead and ?name=front answered the same picture";
}

// robot.extra_cameras: the tabletop's optional wrist camera joins the UI's cameras, served
// like the others (check_world fetches every camera /v1/scene lists) and not the front view.
TEST(WorldServe, TabletopWristCameraIsServedWhenTheRobotRendersIt) {
  auto w = start_world("tabletop", 0, 0, {"wrist"});
  const json scene = body_json(http_request(w->server->port(), "GET", "/v1/scene"));
  std::vector<std::string> names;
  for (const json& c : scene["cameras"]) names.push_back(c["name"]);
  ASSERT_NE(std::find(names.begin(), names.end(), "wrist"), names.end()) << scene["cameras"];
  check_world("tabletop", *w);
  EXPECT_TRUE(fetch_camera(w->server->port(), "wrist").body !=
              fetch_camera(w->server->port(), "front").body);
}

}  // namespace
}  // namespace vla::serve::testing
