// `vla sounds`: the sound corpus written to disk as a user would ask for it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using vla::testing::fresh_dir;
using vla::testing::run_vla;

TEST(SoundsCli, WritesWavsAndCaptions) {
  const fs::path out = fresh_dir("sounds_cli_out");
  const auto run =
      run_vla("sounds --out " + out.string() + " --clips 6 --split held_out_combinations --seed 4");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("held-out pairs:"), std::string::npos) << run.output;
  const fs::path dir = out / "held_out_combinations";
  std::ifstream jsonl(dir / "clips.jsonl");
  int rows = 0;
  for (std::string line; std::getline(jsonl, line); ++rows) {
    const auto row = nlohmann::json::parse(line);
    EXPECT_TRUE(fs::is_regular_file(dir / row["file"].get<std::string>())) << line;
    EXPECT_GE(row["labels"].size(), 2u) << line;  // a held-out pair, at least
    EXPECT_FALSE(row["caption"].get<std::string>().empty());
    EXPECT_TRUE(row["seed"].is_number_unsigned());
  }
  EXPECT_EQ(rows, 6);
  // Same arguments, same bytes.
  const fs::path again = fresh_dir("sounds_cli_again");
  ASSERT_EQ(run_vla("sounds --out " + again.string() +
                    " --clips 6 --split held_out_combinations --seed 4")
                .exit_code,
            0);
  std::ifstream a(dir / "000003.wav", std::ios::binary),
      b(again / "held_out_combinations" / "000003.wav", std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}),
            std::string(std::istreambuf_iterator<char>(b), {}));
}

TEST(SoundsCli, RendersSpeechWithEspeak) {
  const fs::path out = fresh_dir("sounds_cli_speech");
  const auto run = run_vla("sounds --out " + out.string() + " --clips 3 --speech 2");
  if (run.output.find("espeak-ng not found") != std::string::npos) {
    GTEST_SKIP() << "espeak-ng is not installed (scripts/setup)";
  }
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::is_regular_file(out / "speech_bank" / "manifest.tsv"));
  EXPECT_TRUE(fs::is_regular_file(out / "train" / "clips.jsonl"));
  EXPECT_EQ(run.output.find("no speech class"), std::string::npos) << run.output;
}

TEST(SoundsCli, BadArgumentsExitWithAMessage) {
  const fs::path out = fresh_dir("sounds_cli_bad");
  EXPECT_EQ(run_vla("sounds --clips 3").exit_code, 2);  // --out is required
  EXPECT_EQ(run_vla("sounds --out " + out.string() + " --split test").exit_code, 2);
  const auto missing = run_vla("sounds --out " + out.string() + " --speech-bank /nonexistent/bank");
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("not a speech bank"), std::string::npos) << missing.output;
}

}  // namespace
