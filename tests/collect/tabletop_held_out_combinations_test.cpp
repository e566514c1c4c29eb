// The tabletop recorder never shows a held-out (kind, colour) pair (the `instruct` suite's
// novel_combo category: orange cube, white cylinder, green tape, blue sponge), end to end: the
// words of every recorded episode — its instruction and its annotations, whose caption names
// every object's colour — never pair those colours with those kinds. By the palette odds about
// two raw scenes in three have a pair (tests/sim/tabletop_instruct_test.cpp counts them), so 8
// episodes would show one with near certainty if the recorder did not exclude them.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/temp_dir.h"
#include "vla/collect/episode_recorder.h"
#include "vla/data/episode_dataset.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {

TEST(TabletopRecorder, NeverRecordsAHeldOutKindColourPair) {
  const auto dir = vla::testing::fresh_dir("tabletop_held_out_pairs");
  EpisodeRecorderOptions o;
  o.env.image_width = o.env.image_height = 16;
  o.env.physics_hz = 250;
  o.targets = {"pick_place", "attribute", "context", "relational"};
  o.episodes = 8;
  o.seed = 11;
  ASSERT_EQ(record_episodes(dir, sim::find_world("tabletop"), o), 8);
  data::EpisodeReader reader(dir);
  int captions = 0;
  for (int i = 0; i < reader.size(); ++i) {
    const data::Episode e = reader.read(i);
    const std::string words = e.instruction + " " + e.annotations;
    captions += words.find("caption") != std::string::npos ? 1 : 0;
    for (const char* pair : {"orange cube", "white cylinder", "green tape", "blue sponge"}) {
      EXPECT_EQ(words.find(pair), std::string::npos)
          << pair << " in episode " << i << ": " << words;
    }
  }
  EXPECT_EQ(captions, 8);
}

}  // namespace
}  // namespace vla::collect
