// `vla sim` over World: the same command runs every registered world's expert, saves what a
// person looks at (cameras, the world's map and views, composite, GIF, sound) and refuses
// unknown worlds, targets, interfaces and cameras naming what exists.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using vla::testing::fresh_path;
using vla::testing::run_vla;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(SimCli, NavEpisodeSavesCameraMapChaseCompositeAndGif) {
  const fs::path dir = fresh_path("sim_cli_nav");
  const auto run = run_vla(
      "sim --task nav --seed 3 --target ball --width 32 --height 32 "
      "--save-frames " +
      dir.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(has(run.output, "target ball")) << run.output;
  EXPECT_TRUE(has(run.output, "\"action\"")) << "per-step lines show the JSON command\n"
                                             << run.output;
  EXPECT_TRUE(has(run.output, "success after")) << run.output;
  for (const char* f :
       {"front_0000.png", "map_0000.png", "chase_0000.png", "frame_0001.png", "episode.gif"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "episode.wav")) << "nav has no sound";
}

TEST(SimCli, TabletopBellEpisodeWritesBothCamerasAndTheSoundTrack) {
  const fs::path dir = fresh_path("sim_cli_tabletop");
  const auto run = run_vla(
      "sim --task tabletop --family bell --seed 3 --width 24 --height 24 "
      "--quiet --save-frames " +
      dir.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(has(run.output, "bell at")) << run.output;
  EXPECT_FALSE(has(run.output, "step 1:")) << "--quiet drops per-step lines\n" << run.output;
  for (const char* f :
       {"overhead_0000.png", "front_0000.png", "frame_0000.png", "episode.gif", "episode.wav"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "wrist_0000.png")) << "the wrist camera is optional";
}

TEST(SimCli, OptionalCameraIsRenderedWhenAsked) {
  const fs::path dir = fresh_path("sim_cli_wrist");
  const auto run = run_vla(
      "sim --task tabletop --family pick_place --seed 1 --width 16 "
      "--height 16 --quiet --camera wrist --save-frames " +
      dir.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir / "wrist_0000.png"));
}

// The test-only world has no code in apps/: `vla sim` runs it through its descriptor alone.
TEST(SimCli, ExpertEvaluationRunsTheTestOnlyWorld) {
  const auto run = run_vla("sim --task probe --evaluate-expert 6");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(has(run.output, "expert (probe, joint_delta): 6/6 successes")) << run.output;
}

TEST(SimCli, UnknownNamesAreRefusedListingTheKnownOnes) {
  auto run = run_vla("sim --task moon");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(has(run.output, "moon") && has(run.output, "tabletop")) << run.output;

  run = run_vla("sim --task nav --target spoon");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(has(run.output, "spoon") && has(run.output, "medkit")) << run.output;

  run = run_vla("sim --task nav --interface joint_delta");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(has(run.output, "joint_delta") && has(run.output, "twist")) << run.output;

  run = run_vla("sim --task nav --camera wrist");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_TRUE(has(run.output, "wrist") && has(run.output, "front_depth")) << run.output;
}

}  // namespace
