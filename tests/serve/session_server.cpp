#include <gtest/gtest.h>

#include "serve_fixture.h"
#include "test_client.h"
#include "vla/runtime/policy_source.h"
#include "vla/runtime/session.h"
#include "vla/serve/server.h"
#include "vla/sim/world.h"
#include "world_policy.h"

namespace vla::serve::testing {

SessionServer::SessionServer(const std::string& world,
                             const std::function<void(runtime::RuntimeConfig&)>& tweak) {
  source = runtime::load_policy_source(world_policy_dir(world));
  config.world = world;
  config.seed = 3;
  config.target = config.sim_world().default_target();
  if (tweak) tweak(config);
  session = runtime::make_sim_session(config, source);
  ServerConfig sc;
  sc.port = 0;
  sc.worker_threads = 2;
  server = std::make_unique<Server>(sc, source, session);
  server->start();
  port = server->port();
}

SessionServer::~SessionServer() {
  if (server) server->stop();
  server.reset();
  session.reset();
}

std::string SessionServer::instruction() const {
  return config.sim_world().instructions(config.target, sim::InstructionSplit::kTrain).front();
}

nlohmann::json get_json(int port, const std::string& target) {
  const HttpResult r = http_request(port, "GET", target);
  EXPECT_EQ(r.status, 200) << target << ": " << r.body;
  return nlohmann::json::parse(r.body, nullptr, /*allow_exceptions=*/false);
}

nlohmann::json body_json(const HttpResult& r) {
  return nlohmann::json::parse(r.body, nullptr, /*allow_exceptions=*/false);
}

std::string error_of(const HttpResult& r) {
  const nlohmann::json j = body_json(r);
  return j.is_object() && j.contains("error") ? j["error"].get<std::string>() : "<no error field>";
}

nlohmann::json status_of(int port) {
  return body_json(http_request(port, "GET", "/v1/status"));
}

int post_json(int port, const std::string& target, const nlohmann::json& body) {
  const HttpResult r = http_request(port, "POST", target, body.dump());
  EXPECT_EQ(r.status, 200) << target << ": " << r.body;
  return r.status;
}

}  // namespace vla::serve::testing
