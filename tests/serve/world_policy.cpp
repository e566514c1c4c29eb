#include "world_policy.h"

#include <unistd.h>

#include <algorithm>

#include "tests/support/tiny_policy.h"
#include "vla/policy/policy.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"

namespace vla::serve::testing {

void write_world_policy(const std::filesystem::path& dir, const std::string& world,
                        std::uint64_t seed) {
  const sim::Features& f = sim::find_world(world).features();
  policy::PolicyConfig config = vla::testing::tiny_policy_config("flow");
  const bool has_front = std::any_of(f.cameras.begin(), f.cameras.end(),
                                     [](const sim::CameraFeature& c) { return c.name == "front"; });
  config.cameras = {has_front ? std::string("front") : f.cameras.front().name};
  config.state_dim = static_cast<std::int64_t>(f.state.size());
  config.action_dim = f.actions.front().dim();
  config.chunk_size = 10;
  config.validate();
  auto p = policy::Policy::create(config, vla::testing::command_tokenizer_json(), seed);
  p->model()->eval();
  p->save(dir);
}

std::filesystem::path world_policy_dir(const std::string& world) {
  const auto dir = std::filesystem::path(VLA_TEST_TMP_DIR) /
                   ("serve_world_policy_" + world + "_" + std::to_string(::getpid()));
  if (!std::filesystem::exists(dir / "config.json")) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    write_world_policy(dir, world);
  }
  return dir;
}

}  // namespace vla::serve::testing
