// The scene QA recorder over the tabletop world (sim/worlds/tabletop/tabletop_scene_qa.h): a
// held-out set round-trips through data::read_qa_csv row for row as its QaSource draws them
// (scene i from mix_seed(seed, i)), with one front image per scene; a training set with the
// same seed is a different set (other scenes: no held-out pair), and the recording says which.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.h"
#include "vla/collect/qa_recorder.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/rng.h"
#include "vla/data/qa_dataset.h"
#include "vla/sim/recording.h"
#include "vla/sim/registry.h"

namespace vla::collect {
namespace {
namespace fs = std::filesystem;

QaRecorderOptions tabletop_options(bool held_out) {
  QaRecorderOptions o;
  o.examples = 7;  // 3 + 3 + 1 rows: the last scene is cut short
  o.questions_per_image = 3;
  o.seed = 9;
  o.held_out_questions = held_out;
  o.env.image_width = o.env.image_height = 32;
  return o;
}

TEST(TabletopQaRecorder, HeldOutSetRoundTripsThroughTheCsvReader) {
  const sim::World& world = sim::find_world("tabletop");
  const fs::path dir = vla::testing::fresh_dir("tabletop_qa_held_out");
  const QaRecorderOptions o = tabletop_options(true);
  ASSERT_EQ(record_qa_dataset(dir, world, o), 7);
  const auto rows = data::read_qa_csv(dir / data::kQaCsvName);
  ASSERT_EQ(rows.size(), 7u);
  auto source = world.recording().qa_source(o.env);
  for (int scene = 0; scene < 3; ++scene) {
    const sim::QaScene drawn = source->scene(mix_seed(o.seed, scene), 3, true);
    const Image image = read_png(dir / data::kQaImageDir / data::qa_image_name(scene));
    EXPECT_EQ(image.width, 32);
    EXPECT_EQ(image.pixels, drawn.image.pixels) << "scene " << scene;
    for (int k = 0; k < 3 && scene * 3 + k < 7; ++k) {
      const data::QaRecord& r = rows[static_cast<std::size_t>(scene * 3 + k)];
      EXPECT_EQ(r.image_file_name, data::qa_image_name(scene));
      EXPECT_EQ(r.question, drawn.rows[static_cast<std::size_t>(k)].first);
      EXPECT_EQ(r.answer, drawn.rows[static_cast<std::size_t>(k)].second);
    }
  }
  const auto recording = nlohmann::json::parse(read_file(dir / data::kQaRecordingName));
  EXPECT_EQ(recording.at("world"), "tabletop");
  EXPECT_EQ(recording.at("held_out_questions"), true);
  EXPECT_EQ(recording.at("camera"), "front");
  // Resuming a finished set changes nothing.
  EXPECT_EQ(record_qa_dataset(dir, world, o), 7);
  EXPECT_EQ(data::read_qa_csv(dir / data::kQaCsvName), rows);

  const fs::path train = vla::testing::fresh_dir("tabletop_qa_train");
  ASSERT_EQ(record_qa_dataset(train, world, tabletop_options(false)), 7);
  EXPECT_NE(data::read_qa_csv(train / data::kQaCsvName), rows);
}

}  // namespace
}  // namespace vla::collect
