// `vla bench --quick --json F` runs and writes valid JSON: the sections are present, every
// number is finite, and each side-by-side comparison carries a `ratio`. No wall-clock bounds.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "harness/python_reference.h"

namespace {

int run(const std::string& command, std::string* output) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr)
    *output += buf.data();
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Every number anywhere in `j` is finite (JSON cannot hold NaN; nlohmann writes it as null, so
// also no null where a number was expected is checked by the key tests below).
void expect_finite(const nlohmann::json& j, const std::string& path) {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << path;
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) expect_finite(it.value(), path + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      expect_finite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

double number(const nlohmann::json& j, const std::string& key) {
  EXPECT_TRUE(j.contains(key) && j[key].is_number()) << key << " in " << j.dump();
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

TEST(BenchCli, QuickWritesValidJson) {
  const auto file = std::filesystem::path(VLA_TEST_TMP_DIR) / "bench_quick.json";
  std::filesystem::create_directories(file.parent_path());
  std::filesystem::remove(file);
  std::string out;
  const int rc = run(std::string(VLA_BINARY) + " bench --quick --json " + file.string(), &out);
  ASSERT_EQ(rc, 0) << out;
  std::ifstream in(file);
  ASSERT_TRUE(in.good()) << "no JSON written; output:\n" << out;
  nlohmann::json j = nlohmann::json::parse(in);
  expect_finite(j, "$");
  EXPECT_GT(number(j["sgemm"], "gflops"), 0.0);
  for (const char* head : {"flow", "diffusion", "token", "json"}) {
    SCOPED_TRACE(head);
    ASSERT_TRUE(j["policies"].contains(head));
    const auto& p = j["policies"][head];
    EXPECT_GT(number(p["act"], "p50_ms"), 0.0);
    EXPECT_GE(number(p["act"], "p99_ms"), number(p["act"], "p50_ms"));
    EXPECT_GT(number(p["prefix"], "p50_ms"), 0.0);
    EXPECT_GT(number(p, "step_ms"), 0.0);
    ASSERT_TRUE(j["training"].contains(head));
    EXPECT_GT(number(j["training"][head], "samples_per_s"), 0.0);
  }
  for (const char* head : {"flow", "diffusion"}) {
    EXPECT_GT(number(j["policies"][head]["gflops"], "prefill"), 0.0);
    EXPECT_GT(number(j["policies"][head]["gflops"], "expert"), 0.0);
  }
  for (const char* head : {"token", "json"}) {
    const auto& d = j["decoding"][head];
    EXPECT_GT(number(d, "cached_ms"), 0.0);
    EXPECT_GT(number(d, "recompute_ms"), 0.0);
    EXPECT_GT(number(d, "ratio"), 0.0);
    EXPECT_TRUE(d["same_output"].get<bool>()) << d.dump();
  }
  ASSERT_TRUE(j["sim"].is_object());
  EXPECT_FALSE(j["sim"].empty());
  for (auto it = j["sim"].begin(); it != j["sim"].end(); ++it) {
    EXPECT_TRUE(it.value().contains("no_render_steps_per_s")) << it.key();
    if (it.key() != "nav" && it.value().contains("error")) continue;  // reported, not hidden
    EXPECT_GT(number(it.value(), "render_steps_per_s"), 0.0) << it.key();
  }
  // The RL tasks (loco's controller training) are timed on one and two threads.
  ASSERT_TRUE(j["rl"].contains("loco/lmo")) << j["rl"].dump();
  EXPECT_GT(number(j["rl"]["loco/lmo"], "env_steps_per_s_threads_1"), 0.0);
  EXPECT_GT(number(j["rl"]["loco/lmo"], "env_steps_per_s_threads_2"), 0.0);
  EXPECT_GT(number(j["sim"]["loco"], "no_render_steps_per_s"), 0.0);  // joint interface
  ASSERT_TRUE(j["sim"].contains("nav"));
  EXPECT_GT(number(j["sim"]["nav"], "no_render_steps_per_s"), 0.0);
  EXPECT_GT(number(j["inference_mode"], "ratio"), 0.0);
  EXPECT_GT(number(j["policies"]["flow"]["integrate"], "ratio"), 0.0);
  if (vla::bench::python_has_torch()) {
    for (const char* head : {"flow", "token"}) {
      SCOPED_TRACE(head);
      const auto& c = j["python"][head];
      EXPECT_TRUE(c["parity_ok"].get<bool>()) << c.dump();
      EXPECT_GT(number(c, "ratio"), 0.0);
    }
    EXPECT_GT(number(j["training"]["flow"], "ratio"), 0.0);
    // The token head's training step is compared too, after its loss parity.
    EXPECT_GT(number(j["training"]["token"], "ratio"), 0.0);
    EXPECT_LT(number(j["training"]["token"], "python_loss_abs_diff"), 1e-4);
  } else {
    EXPECT_TRUE(j["python"].contains("skipped")) << j["python"].dump();
  }
}

}  // namespace
