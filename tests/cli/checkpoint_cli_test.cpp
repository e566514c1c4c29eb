// `vla eval --policy DIR` on broken checkpoints (models/nav_demo copied and damaged): NaN
// weights, a zeroed normalization.json, a 2^40 chunk_size — each exits 1 with a message naming
// the tensor, the field or the key, instead of evaluating NaN actions and exiting 0.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"
#include "vla/core/file_io.h"
#include "vla/core/safetensors.h"

namespace {

namespace fs = std::filesystem;

using vla::testing::run_vla;
using vla::testing::VlaRun;

fs::path demo_copy(const std::string& name) {
  const fs::path dir = vla::testing::fresh_dir(name);
  for (const auto& f : fs::directory_iterator(fs::path(VLA_SOURCE_DIR) / "models" / "nav_demo"))
    fs::copy_file(f.path(), dir / f.path().filename());
  return dir;
}

VlaRun eval(const fs::path& policy) {
  return run_vla("eval --policy " + policy.string() + " --closed-loop 1 --targets ball --out " +
                 (policy.parent_path() / (policy.filename().string() + "_report")).string());
}

TEST(CheckpointCli, EvalRefusesNanWeightsNamingTheTensor) {
  const fs::path dir = demo_copy("cli_nan_weights");
  const std::string victim = "backbone.model.norm.weight";
  std::uint64_t offset = 0;
  {
    const auto file = vla::safetensors::File::open(dir / "model.safetensors");
    ASSERT_TRUE(file.contains(victim));
    ASSERT_EQ(file.tensor(victim).dtype, vla::safetensors::Dtype::kF32);
    offset = file.data_start() + file.tensor(victim).data_begin;
  }
  {
    std::fstream f(dir / "model.safetensors", std::ios::in | std::ios::out | std::ios::binary);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    f.seekp(static_cast<std::streamoff>(offset));
    f.write(reinterpret_cast<const char*>(&nan), sizeof nan);
  }
  const VlaRun run = eval(dir);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("non-finite weights"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("tensor '" + victim + "': 1 of "), std::string::npos) << run.output;
}

TEST(CheckpointCli, EvalRefusesAZeroedNormalizationJson) {
  const fs::path dir = demo_copy("cli_zeroed_norm");
  auto norm = nlohmann::json::parse(vla::read_file(dir / "normalization.json"));
  for (auto& v : norm["action"]["std"]) v = 0.0;
  vla::write_file_atomic(dir / "normalization.json", norm.dump(2));
  const VlaRun run = eval(dir);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("normalization.json: action.std[0] is 0"), std::string::npos)
      << run.output;
}

TEST(CheckpointCli, EvalRefusesAHugeChunkSizeInOneLine) {
  const fs::path dir = demo_copy("cli_huge_chunk");
  auto config = nlohmann::json::parse(vla::read_file(dir / "config.json"));
  config["chunk_size"] = std::int64_t{1} << 40;
  vla::write_file_atomic(dir / "config.json", config.dump(2));
  const VlaRun run = eval(dir);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("policy.chunk_size is 1099511627776, above its limit of 1024"),
            std::string::npos)
      << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
}

TEST(CheckpointCli, TheShippedDemoCheckpointStillLoads) {
  const fs::path dir = demo_copy("cli_demo_ok");
  const VlaRun run =
      run_vla("eval --policy " + dir.string() +
              " --closed-loop 1 --targets ball --max-steps 3 --gif-episodes 0 --out " +
              (dir.parent_path() / "cli_demo_ok_report").string());
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

}  // namespace
