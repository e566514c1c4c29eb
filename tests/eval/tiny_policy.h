// Tiny untrained policies for the evaluator tests: a JSON-command one (the seed-001 head, k = 2
// samples) and a twist one (flow matching, [v, omega] chunks of 4). Built on the policy tests'
// tiny backbone and tokenizer (tests/policy/test_util.h).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "../policy/test_util.h"
#include "vla/policy/policy.h"

namespace vla::eval::testing {

inline const std::string& tokenizer_json() {
  static const std::string json = policy::testing::command_tokenizer_json();
  return json;
}

inline policy::PolicyConfig tiny_config(const std::string& head) {
  policy::PolicyConfig c = policy::testing::tiny_policy_config(head);
  if (head == "json") {
    c.json.samples = 2;
    c.json.temperature = 0.7;
  }
  return c;
}

// A fresh, empty directory under the test tmp dir.
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::path(VLA_TEST_TMP_DIR) / ("eval_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// In eval mode, ready for act().
inline std::shared_ptr<policy::Policy> tiny_policy(const std::string& head,
                                                   std::uint64_t seed = 0) {
  auto p = policy::Policy::create(tiny_config(head), tokenizer_json(), seed);
  p->model()->eval();
  return p;
}

}  // namespace vla::eval::testing
