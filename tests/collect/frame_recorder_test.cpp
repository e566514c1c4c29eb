// The frame set recorder (collect/frame_recorder.h) over the nav world's generator: files and
// labels that agree with each frame's geometry, rotate frames near the target on request,
// determinism; a world without a frame set is refused. (The generator's names and composition:
// tests/sim/nav_frame_set_test.cpp.)
#include "vla/collect/frame_recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/json_command.h"
#include "vla/data/frame_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {
namespace fs = std::filesystem;

using data::FrameRecord;
using data::kFrameCsvName;
using data::kFrameImageDir;
using data::read_frame_csv;
using vla::testing::fresh_dir;

// A small recording: every frame exists, decodes, and its name, label and geometry agree.
TEST(FrameRecorder, SmallDatasetIsConsistent) {
  const fs::path dir = fresh_dir("frames");
  FrameRecorderOptions options;
  options.counts = {
      {"no_target", 2}, {"stop", 1}, {"move_forward", 2}, {"rotate_left", 1}, {"rotate_right", 1}};
  options.seed = 11;
  const auto frames = record_frame_dataset(dir, sim::find_world("nav"), options);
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
    const auto parsed = parse_json_command(r.output);
    ASSERT_TRUE(parsed.command) << r.output;
    std::smatch m;
    if (std::regex_match(r.image_file_name, m, distance_name)) {
      const double d = std::stod(m[1]);
      ASSERT_EQ(parsed.command->kind, JsonCommand::Kind::kMove);
      EXPECT_NEAR(parsed.command->distance_m, std::max(0.0, d - 0.41), 0.006) << r.image_file_name;
      EXPECT_NEAR(frames[i].facts.at("distance_m").get<double>(), d, 0.006);
    } else if (std::regex_match(r.image_file_name, m, rotate_name)) {
      ASSERT_EQ(parsed.command->kind, JsonCommand::Kind::kRotate);
      EXPECT_NEAR(parsed.command->angle_deg, 10, 1e-9);
      EXPECT_EQ(parsed.command->is_clockwise, m[1] == "right");
      EXPECT_TRUE(frames[i].facts.at("visible").get<bool>());
      EXPECT_EQ(frames[i].facts.at("bearing_rad").get<double>() < 0, m[1] == "right");
      EXPECT_EQ(frames[i].facts.at("category"), "rotate_" + m[1].str());
    } else if (std::regex_match(r.image_file_name, m, none_name)) {
      EXPECT_EQ(*parsed.command, JsonCommand::rotate(30, false));
      EXPECT_FALSE(frames[i].facts.at("visible").get<bool>());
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
  options.counts = {{"rotate_left", 12}, {"rotate_right", 12}};
  auto nearest = [&](const std::string& name) {
    double d = 1e9;
    for (const auto& f : record_frame_dataset(fresh_dir(name), sim::find_world("nav"), options)) {
      EXPECT_TRUE(f.facts.at("visible").get<bool>());
      EXPECT_EQ(f.facts.at("bearing_rad").get<double>() < 0,
                f.facts.at("category") == "rotate_right");
      d = std::min(d, f.facts.at("distance_m").get<double>());
    }
    return d;
  };
  // The view's distance (camera to the target's surface) is not the placement distance (camera
  // to the surface plus a box half-size along the aim, with the target off-centre), so the bounds
  // allow 0.15 m.
  const double by_default = nearest("rotate_default");
  EXPECT_GE(by_default, 0.7 - 0.15);
  options.settings["rotate_from_m"] = 0.25;
  const double near = nearest("rotate_near");
  EXPECT_LT(near, 0.45);
  EXPECT_LT(near, by_default - 0.2);
  EXPECT_GE(near, 0.25 - 0.15);
  options.settings["rotate_from_m"] = 0.1;
  const fs::path bad = fresh_dir("rotate_bad");
  EXPECT_THROW(record_frame_dataset(bad / "set", sim::find_world("nav"), options), vla::Error);
  EXPECT_FALSE(fs::exists(bad / "set"));  // refused before anything is written
}

TEST(FrameRecorder, SameSeedGivesIdenticalFiles) {
  FrameRecorderOptions options;
  options.targets = {"ball"};
  options.counts = {
      {"no_target", 1}, {"stop", 1}, {"move_forward", 1}, {"rotate_left", 1}, {"rotate_right", 1}};
  const fs::path a = fresh_dir("frames_a"), b = fresh_dir("frames_b");
  record_frame_dataset(a, sim::find_world("nav"), options);
  record_frame_dataset(b, sim::find_world("nav"), options);
  EXPECT_EQ(read_file(a / kFrameCsvName), read_file(b / kFrameCsvName));
  for (const auto& r : read_frame_csv(a / kFrameCsvName)) {
    EXPECT_EQ(read_file(a / kFrameImageDir / r.image_file_name),
              read_file(b / kFrameImageDir / r.image_file_name));
  }
}

TEST(FrameRecorder, RefusesAWorldWithoutAFrameSet) {
  const fs::path dir = fresh_dir("frames_tabletop");
  try {
    record_frame_dataset(dir / "set", sim::find_world("tabletop"), FrameRecorderOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tabletop world has no frame dataset"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "set"));
}

}  // namespace
}  // namespace vla::collect
