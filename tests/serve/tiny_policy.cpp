// The suite's torch translation unit: builds the tiny policy (the policy tests' tiny config and
// tokenizer, tests/support/tiny_policy.h) and saves it as a checkpoint; the rest of the fixture
// needs no torch.
#include "tests/support/tiny_policy.h"

#include <unistd.h>

#include <limits>

#include "serve_fixture.h"
#include "vla/core/image.h"
#include "vla/policy/policy.h"
#include "vla/runtime/policy_source.h"
#include "vla/serve/base64.h"

namespace vla::serve::testing {

void write_tiny_policy(const std::filesystem::path& dir, const std::string& head,
                       std::uint64_t seed) {
  policy::PolicyConfig config = vla::testing::tiny_policy_config(head);
  if (head == "json") config.json.samples = 1;
  auto p = policy::Policy::create(config, vla::testing::command_tokenizer_json(), seed);
  p->model()->eval();
  p->save(dir);
}

std::shared_ptr<runtime::ActionSource> nan_policy_source() {
  auto p = policy::Policy::create(vla::testing::tiny_policy_config("flow"),
                                  vla::testing::command_tokenizer_json(), 0);
  {
    torch::NoGradGuard g;
    p->model()->action_normalizer->mean.fill_(std::numeric_limits<float>::quiet_NaN());
  }
  p->model()->eval();
  return runtime::make_policy_source(p);
}

std::filesystem::path tiny_policy_dir(const std::string& head) {
  const auto dir = std::filesystem::path(VLA_TEST_TMP_DIR) /
                   ("serve_policy_" + head + "_" + std::to_string(::getpid()));
  if (!std::filesystem::exists(dir / "config.json")) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    write_tiny_policy(dir, head);
  }
  return dir;
}

ServeFixture::~ServeFixture() {
  if (server) server->stop();
  server.reset();
  session.reset();
}

std::unique_ptr<ServeFixture> start_server(ServerConfig config, bool with_session,
                                           const std::string& head) {
  auto f = std::make_unique<ServeFixture>();
  f->source = runtime::load_policy_source(tiny_policy_dir(head));
  if (with_session) {
    runtime::RuntimeConfig rc;
    rc.seed = 3;
    rc.target = "medkit";
    f->session = runtime::make_sim_session(rc, f->source);
  }
  if (config.port == 8000) config.port = 0;
  config.worker_threads = std::max(config.worker_threads, 2);
  f->server = std::make_unique<Server>(config, f->source, f->session);
  f->server->start();
  f->port = f->server->port();
  return f;
}

std::string png_base64(int width, int height, int shade) {
  Image image(width, height, 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at(x, y, 0) = static_cast<std::uint8_t>((x * 8 + shade) & 255);
      image.at(x, y, 1) = static_cast<std::uint8_t>((y * 8) & 255);
      image.at(x, y, 2) = static_cast<std::uint8_t>(shade & 255);
    }
  }
  return base64_encode(encode_png(image));
}

}  // namespace vla::serve::testing
