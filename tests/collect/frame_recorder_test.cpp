// The seed-001 frame set recorder (collect/frame_recorder.h): the seed's file names, Table 4.1's
// composition, labels that agree with each frame's geometry, determinism.
#include "vla/collect/frame_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>

#include "../sim/fresh_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/data/frame_dataset.h"
#include "vla/sim/nav_command.h"

namespace vla::collect {
namespace {
namespace fs = std::filesystem;

using data::FrameRecord;
using data::kFrameCsvName;
using data::kFrameImageDir;
using data::read_frame_csv;
using vla::testing::fresh_dir;

TEST(FrameFileName, FollowsTheSeedConvention) {
  using sim::nav::NavCategory;
  EXPECT_EQ(frame_file_name(NavCategory::kMoveForward, "ball", 1.5, 67), "1.50_from_ball_67.png");
  EXPECT_EQ(frame_file_name(NavCategory::kRotateLeft, "medkit", 0, 1), "rotate_left_medkit_1.png");
  EXPECT_EQ(frame_file_name(NavCategory::kNoTarget, "trash_bin", 0, 38), "no_trash_bin_38.png");
  EXPECT_EQ(frame_file_name(NavCategory::kStop, "ball", 0.413, 76), "0.41_from_ball_76.png");
}

TEST(FrameCounts, DefaultIsTable41) {
  const FrameCounts c;
  EXPECT_EQ(c.total(), 350);
  EXPECT_EQ(c.no_target, 100);
  EXPECT_EQ(c.move_forward, 100);
  EXPECT_EQ(FrameCounts::proportional(350).total(), 350);
  EXPECT_EQ(FrameCounts::proportional(350).stop, 50);
}

// A small recording: every frame exists, decodes, and its name, label and geometry agree.
TEST(FrameRecorder, SmallDatasetIsConsistent) {
  const fs::path dir = fresh_dir("frames");
  FrameRecorderOptions options;
  options.counts = FrameCounts{2, 1, 2, 1, 1};
  options.seed = 11;
  const auto frames = record_frame_dataset(dir, options);
  ASSERT_EQ(frames.size(), 21u);
  const auto records = read_frame_csv(dir / kFrameCsvName);
  ASSERT_EQ(records.size(), frames.size());
  const std::regex distance_name(R"((\d+\.\d\d)_from_(ball|medkit|trash_bin)_(\d+)\.png)");
  const std::regex rotate_name(R"(rotate_(left|right)_(ball|medkit|trash_bin)_(\d+)\.png)");
  const std::regex none_name(R"(no_(ball|medkit|trash_bin)_(\d+)\.png)");
  std::set<std::string> names;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const FrameRecord& r = records[i];
    EXPECT_TRUE(names.insert(r.image_file_name).second) << "duplicate " << r.image_file_name;
    const Image image = read_png(dir / kFrameImageDir / r.image_file_name);
    EXPECT_EQ(image.width, 128);
    const auto parsed = sim::parse_nav_command(r.output);
    ASSERT_TRUE(parsed.command) << r.output;
    std::smatch m;
    if (std::regex_match(r.image_file_name, m, distance_name)) {
      const double d = std::stod(m[1]);
      ASSERT_EQ(parsed.command->kind, sim::NavCommand::Kind::kMove);
      EXPECT_NEAR(parsed.command->distance_m, std::max(0.0, d - 0.41), 0.006) << r.image_file_name;
      EXPECT_NEAR(frames[i].view.distance_m, d, 0.006);
    } else if (std::regex_match(r.image_file_name, m, rotate_name)) {
      ASSERT_EQ(parsed.command->kind, sim::NavCommand::Kind::kRotate);
      EXPECT_NEAR(parsed.command->angle_rad * 180 / 3.14159265358979, 10, 1e-9);
      EXPECT_EQ(parsed.command->clockwise, m[1] == "right");
      EXPECT_TRUE(frames[i].view.visible);
      EXPECT_EQ(frames[i].view.bearing_rad < 0, m[1] == "right");
    } else if (std::regex_match(r.image_file_name, m, none_name)) {
      EXPECT_EQ(*parsed.command, sim::NavCommand::rotate_deg(30, false));
      EXPECT_FALSE(frames[i].view.visible);
    } else {
      ADD_FAILURE() << "unexpected name " << r.image_file_name;
    }
  }
}

// rotate_from_m moves the rotate frames' near end: by default none is nearer than 0.7 m; from
// 0.25 m some are, and the target is still in view on the side the frame turns to.
TEST(FrameRecorder, RotateFramesCanStartNearTheTarget) {
  FrameRecorderOptions options;
  options.targets = {"medkit"};
  options.counts = FrameCounts{0, 0, 0, 12, 12};
  auto nearest = [&](const std::string& name) {
    double d = 1e9;
    for (const auto& f : record_frame_dataset(fresh_dir(name), options)) {
      EXPECT_TRUE(f.view.visible);
      EXPECT_EQ(f.view.bearing_rad < 0, f.category == sim::nav::NavCategory::kRotateRight);
      d = std::min(d, f.view.distance_m);
    }
    return d;
  };
  // The view's distance (camera to the target's surface) is not the placement distance (camera
  // to the surface plus a box half-size along the aim, with the target off-centre), so the bounds
  // allow 0.15 m.
  const double by_default = nearest("rotate_default");
  EXPECT_GE(by_default, 0.7 - 0.15);
  options.rotate_from_m = 0.25;
  const double near = nearest("rotate_near");
  EXPECT_LT(near, 0.45);
  EXPECT_LT(near, by_default - 0.2);
  EXPECT_GE(near, 0.25 - 0.15);
  options.rotate_from_m = 0.1;
  EXPECT_THROW(record_frame_dataset(fresh_dir("rotate_bad"), options), vla::Error);
}

TEST(FrameRecorder, SameSeedGivesIdenticalFiles) {
  FrameRecorderOptions options;
  options.targets = {"ball"};
  options.counts = FrameCounts{1, 1, 1, 1, 1};
  const fs::path a = fresh_dir("frames_a"), b = fresh_dir("frames_b");
  record_frame_dataset(a, options);
  record_frame_dataset(b, options);
  EXPECT_EQ(read_file(a / kFrameCsvName), read_file(b / kFrameCsvName));
  for (const auto& r : read_frame_csv(a / kFrameCsvName)) {
    EXPECT_EQ(read_file(a / kFrameImageDir / r.image_file_name),
              read_file(b / kFrameImageDir / r.image_file_name));
  }
}

}  // namespace
}  // namespace vla::collect
