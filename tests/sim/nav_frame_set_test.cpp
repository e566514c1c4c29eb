// The nav world's frame-set generator (sim/worlds/nav/frame_set.h): the seed's file names,
// Table 4.1's composition, the options it refuses before generating anything.
#include <gtest/gtest.h>

#include "vla/core/error.h"
#include "vla/sim/worlds/nav/frame_set.h"

namespace vla::sim::nav {
namespace {

TEST(FrameFileName, FollowsTheSeedConvention) {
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

TEST(NavFrameSet, SizesFollowTheOptions) {
  FrameSetOptions o;
  EXPECT_EQ(make_frame_set(o)->size(), 1050);  // Table 4.1 for each of the three targets
  o.frames = 14;                               // 4 per target: 14 / 3, in 2:1:2:1:1
  EXPECT_EQ(make_frame_set(o)->size(), 3 * FrameCounts::proportional(4).total());
  o.targets = {"ball"};
  o.counts = {{"stop", 2}, {"rotate_left", 3}};
  EXPECT_EQ(make_frame_set(o)->size(), 5);
}

TEST(NavFrameSet, RefusesUnknownNamesAndBadDistances) {
  auto message = [](const FrameSetOptions& o) {
    try {
      make_frame_set(o);
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument) << e.what();
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  FrameSetOptions category;
  category.counts = {{"sideways", 1}};
  EXPECT_NE(message(category).find("unknown nav label category 'sideways'"), std::string::npos);
  FrameSetOptions target;
  target.targets = {"sofa"};
  EXPECT_NE(message(target).find("sofa"), std::string::npos);
  FrameSetOptions near;
  near.settings["rotate_from_m"] = 0.1;
  EXPECT_NE(message(near).find("must be in [0.2, 3.5] m"), std::string::npos);
  FrameSetOptions setting;
  setting.settings["fov"] = 1.0;
  EXPECT_NE(message(setting).find("no env setting 'fov'"), std::string::npos);
}

}  // namespace
}  // namespace vla::sim::nav
