// The VLM side of tabletop-Instruct as a user runs it: `vla record --task tabletop --qa N
// --held-out` writes a held-out scene QA set, and `vla eval --policy CKPT --qa DIR` scores a
// tiny untrained tabletop-shaped checkpoint (front camera, 7 state values, 10 × 7 flow chunks)
// on it, with caption ("describe the"), referring ("identify the") and the annotation QA kinds
// as separate keys of results.json. Untrained, the accuracy is whatever it is (about 0): the
// test checks the harness, not the model.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/run_vla.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/core/file_io.h"
#include "vla/data/qa_dataset.h"
#include "vla/sim/registry.h"
#include "vla/sim/world.h"

namespace vla {
namespace {
namespace fs = std::filesystem;

// The tabletop shape of tests/serve/world_policy.cpp (that helper belongs to the serve suite).
void write_tabletop_policy(const fs::path& dir) {
  const sim::Features& f = sim::find_world("tabletop").features();
  policy::PolicyConfig config = testing::tiny_policy_config("flow");
  config.cameras = {"front"};
  config.state_dim = static_cast<std::int64_t>(f.state.size());
  config.action_dim = f.actions.front().dim();
  config.chunk_size = 10;
  config.validate();
  auto p = policy::Policy::create(config, testing::cached_command_tokenizer_json(), 0);
  p->model()->eval();
  p->save(dir);
}

TEST(SceneQaCli, RecordsHeldOutTabletopQaAndEvaluatesItPerKind) {
  const fs::path root = testing::fresh_dir("scene_qa_cli");
  const fs::path qa = root / "qa_held_out", ckpt = root / "ckpt", out = root / "eval";
  const auto rec = testing::run_vla(
      "record --task tabletop --qa 9 --questions-per-image 3 "
      "--held-out --width 32 --height 32 --seed 4 --out " +
      qa.string());
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const auto rows = data::read_qa_csv(qa / data::kQaCsvName);
  ASSERT_EQ(rows.size(), 9u);
  const auto recording = nlohmann::json::parse(read_file(qa / data::kQaRecordingName));
  EXPECT_EQ(recording.at("held_out_questions"), true);

  fs::create_directories(ckpt);
  write_tabletop_policy(ckpt);
  const auto ev = testing::run_vla("eval --policy " + ckpt.string() + " --qa " + qa.string() +
                                   " --out " + out.string());
  ASSERT_EQ(ev.exit_code, 0) << ev.output;
  EXPECT_NE(ev.output.find("qa: 9 rows"), std::string::npos) << ev.output;
  const auto results = nlohmann::json::parse(read_file(out / "results.json"));
  const auto& q = results.at("qa");
  EXPECT_EQ(q.at("rows"), 9);
  const auto& kinds = q.at("per_kind");
  // Three scenes × (caption, one annotation question, one referring expression).
  ASSERT_TRUE(kinds.contains("describe the")) << kinds.dump();
  ASSERT_TRUE(kinds.contains("identify the")) << kinds.dump();
  EXPECT_EQ(kinds.at("describe the").at("rows"), 3);
  EXPECT_EQ(kinds.at("identify the").at("rows"), 3);
  int rows_in_kinds = 0;
  for (const auto& [kind, a] : kinds.items()) {
    rows_in_kinds += a.at("rows").get<int>();
    EXPECT_GE(a.at("accuracy").get<double>(), 0.0);
    EXPECT_LE(a.at("accuracy").get<double>(), 1.0);
  }
  EXPECT_EQ(rows_in_kinds, 9);
  EXPECT_GE(kinds.size(), 3u);  // the annotation questions form kinds of their own
}

}  // namespace
}  // namespace vla
