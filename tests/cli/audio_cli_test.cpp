// `vla audio pretrain|align`: the recipes resolve, and bad recipes or directories fail with the
// key or file named, before anything trains.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using vla::testing::fresh_dir;
using vla::testing::run_vla;

const std::string kConfigs = VLA_SOURCE_DIR "/configs/";

TEST(AudioCli, ShippedRecipesResolve) {
  const auto pre = run_vla("audio pretrain --config " + kConfigs +
                           "audio/encoder.yaml --out /tmp/unused --print-config --set steps=7");
  ASSERT_EQ(pre.exit_code, 0) << pre.output;
  EXPECT_NE(pre.output.find("steps: 7"), std::string::npos) << pre.output;
  const auto align = run_vla("audio align --config " + kConfigs +
                             "audio/align.yaml --out /tmp/unused --print-config");
  ASSERT_EQ(align.exit_code, 0) << align.output;
  EXPECT_NE(align.output.find("q_proj"), std::string::npos) << align.output;
}

TEST(AudioCli, BadKeysAndMissingEncoderAreNamed) {
  const auto bad = run_vla("audio pretrain --config " + kConfigs +
                           "audio/encoder.yaml --out /tmp/unused --set encoder.widthz=[8]");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("encoder.widthz"), std::string::npos) << bad.output;
  const fs::path out = fresh_dir("audio_cli_align");
  const auto missing = run_vla("audio align --config " + kConfigs + "audio/align.yaml --out " +
                               out.string() + " --set encoder=" + (out / "nope").string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("config.json"), std::string::npos) << missing.output;
}

}  // namespace
