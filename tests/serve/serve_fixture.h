// Shared setup of the server tests: a tiny untrained Policy saved to a temporary checkpoint
// directory and loaded back through runtime::load_policy_source, a real runtime::Session over the
// real SimRobot, and a serve::Server on a free loopback port. No mocks anywhere.
// Torch-free header (tiny_policy.cpp is the suite's torch translation unit).
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "test_client.h"
#include "vla/runtime/action_source.h"
#include "vla/runtime/runtime_config.h"
#include "vla/runtime/session.h"
#include "vla/serve/server.h"
#include "vla/serve/server_config.h"

namespace vla::serve::testing {

// A tiny untrained policy: ViT on 16×16 "front" images, a 2-layer backbone, and either a flow
// head emitting [4, 2] twist chunks ([v m/s, omega rad/s]) or the JSON-command head.
void write_tiny_policy(const std::filesystem::path& dir, const std::string& head = "flow",
                       std::uint64_t seed = 0);

// The tiny flow policy built in memory with NaN action-normalizer means (Policy::load would
// refuse such a checkpoint), as an ActionSource: every action it computes is NaN.
std::shared_ptr<runtime::ActionSource> nan_policy_source();

// The tiny policy of this test process, written once (per process: ctest runs tests in parallel).
std::filesystem::path tiny_policy_dir(const std::string& head = "flow");

struct ServeFixture {
  std::shared_ptr<runtime::ActionSource> source;
  std::shared_ptr<runtime::Session> session;  // null with `with_session = false`
  std::unique_ptr<Server> server;
  int port = 0;
  ~ServeFixture();
};

// Starts a server on 127.0.0.1, port 0 (any free port), unless `config` says otherwise.
std::unique_ptr<ServeFixture> start_server(ServerConfig config = ServerConfig{},
                                           bool with_session = true,
                                           const std::string& head = "flow");

// A real Session of `world`'s SimRobot (seed 3, the world's default target) driven by the tiny
// untrained policy of the world's shape (world_policy.h), served on 127.0.0.1, port 0, with two
// workers. `tweak` adjusts the RuntimeConfig (step budget, camera sizes, ...) before the session
// is made. Implemented in session_server.cpp (serve_server_tests).
struct SessionServer {
  explicit SessionServer(const std::string& world,
                         const std::function<void(runtime::RuntimeConfig&)>& tweak = {});
  ~SessionServer();  // stops the server before the session goes
  SessionServer(const SessionServer&) = delete;
  SessionServer& operator=(const SessionServer&) = delete;

  // The world's first training instruction for config.target.
  std::string instruction() const;

  runtime::RuntimeConfig config;
  std::shared_ptr<runtime::ActionSource> source;
  std::shared_ptr<runtime::Session> session;
  std::unique_ptr<Server> server;
  int port = 0;
};

// GET / POST (JSON body) on a fresh connection, expecting 200 (a gtest failure naming the target
// and the body otherwise). get_json answers the parsed body, a discarded value when it is no
// JSON; post_json the status.
nlohmann::json get_json(int port, const std::string& target);
int post_json(int port, const std::string& target, const nlohmann::json& body);

// The body parsed as JSON (a discarded value when it is no JSON), and a refused request's
// "error" field ("<no error field>" when it has none).
nlohmann::json body_json(const HttpResult& r);
std::string error_of(const HttpResult& r);

// GET /v1/status, parsed, whatever its status; wait_status polls it until `done(status)` or
// about `seconds` (generous: the machine is loaded) and answers the last one.
nlohmann::json status_of(int port);
template <class Pred>
nlohmann::json wait_status(int port, Pred done, double seconds = 8.0) {
  nlohmann::json s;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  do {
    s = status_of(port);
    if (done(s)) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < until);
  return s;
}

// A PNG of a w×h RGB gradient, base64-encoded (for /v1/act bodies).
std::string png_base64(int width = 32, int height = 32, int shade = 0);

}  // namespace vla::serve::testing
