// The tabletop "bell" suite in closed loop (suite_eval.h, cue_baselines.h): the privileged
// expert succeeds on the positives with no false start; a policy that moves at once (the
// uncued expert, never waiting) false-starts on every negative and every positive, so the
// metric can fail; the bell-detector baseline runs and its rates are reported per class; the
// report carries the cue metrics.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/speech_bank.h"
#include "tests/support/temp_dir.h"
#include "vla/eval/cue_baselines.h"
#include "vla/eval/suite_eval.h"
#include "vla/eval/suite_report.h"
#include "vla/sim/sound_kinds.h"

namespace vla::eval {
namespace {

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

SuiteEvalConfig bell_config() {
  SuiteEvalConfig cfg;
  cfg.world = "tabletop";
  cfg.suite = "bell";
  cfg.episodes_per_template = 1;  // per plain category: 2 positives, 2 negatives
  cfg.episodes_per_class = 1;
  cfg.env_settings = {{"bell_episode_s", 6.0}};
  cfg.image_width = cfg.image_height = 16;
  cfg.failure_gifs = 1;
  return cfg;
}

std::size_t adversarial_classes() {
  return sim::playable_sounds().distractors.size();
}

TEST(BellSuiteEval, ExpertSucceedsOnPositivesWithoutFalseStarts) {
  const SuiteResult r = run_suite_expert(bell_config());
  ASSERT_TRUE(r.cued);
  ASSERT_EQ(r.categories.size(), 4 + adversarial_classes());
  EXPECT_EQ(r.cue.positive_success.episodes, 2);
  EXPECT_EQ(r.cue.positive_success.count, 2);
  EXPECT_EQ(r.cue.positive_false_starts.count, 0);
  EXPECT_EQ(r.cue.negative_false_starts.episodes, static_cast<int>(2 + adversarial_classes()));
  EXPECT_EQ(r.cue.negative_false_starts.count, 0);
  ASSERT_EQ(r.cue.false_starts.size(), r.categories.size());
  for (const RateResult& f : r.cue.false_starts) EXPECT_EQ(f.count, 0) << f.group;
  // The expert hears the ground truth and waits its 0.5 s reaction; then its minimum-jerk start
  // crosses the motion thresholds a few 10 Hz ticks later.
  EXPECT_EQ(r.cue.reactions, 2);
  EXPECT_GE(r.cue.reaction_median_s, 0.5);
  EXPECT_LE(r.cue.reaction_p90_s, 1.0);
  for (const SuiteEpisodeResult& e : r.episodes) {
    EXPECT_TRUE(e.success) << e.template_id << " seed " << e.seed;
    EXPECT_EQ(e.first_motion_s >= 0, e.positive()) << e.template_id;
    EXPECT_EQ(e.first_motion_rule.empty(), !e.positive()) << "a rule names every first motion";
  }
  EXPECT_TRUE(r.failures.empty());

  const std::filesystem::path dir = vla::testing::fresh_dir("bell_suite_expert");
  write_suite_report(dir, r, "expert");
  const nlohmann::json j = nlohmann::json::parse(read(dir / "results.json"));
  ASSERT_TRUE(j.contains("cue")) << j.dump().substr(0, 400);
  EXPECT_EQ(j["cue"]["negative_false_starts"]["rate"], 0.0);
  EXPECT_EQ(j["cue"]["false_starts_per_category"].size(), r.categories.size());
  EXPECT_TRUE(j["episodes"][0].contains("reaction_s"));
  const std::string md = read(dir / "report.md");
  EXPECT_NE(md.find("success on positives"), std::string::npos) << md;
  EXPECT_NE(md.find("false starts, adversarial_piano"), std::string::npos) << md;
  EXPECT_NE(md.find("reaction time"), std::string::npos) << md;
}

TEST(BellSuiteEval, APolicyThatMovesAtOnceFalseStartsEverywhere) {
  const SuiteResult r =
      run_suite_gated_expert([](const Observation&) { return true; }, "impatient", bell_config());
  EXPECT_EQ(r.cue.negative_false_starts.count, r.cue.negative_false_starts.episodes);
  EXPECT_DOUBLE_EQ(r.cue.negative_false_starts.rate(), 1.0);
  EXPECT_EQ(r.cue.positive_false_starts.count, 2) << "it moved before every bell (>= 0.5 s)";
  EXPECT_EQ(r.cue.positive_success.count, 0) << "moving before the bell fails the episode";
  for (const RateResult& f : r.cue.false_starts) EXPECT_EQ(f.count, f.episodes) << f.group;
  for (const SuiteEpisodeResult& e : r.episodes) {
    EXPECT_GE(e.first_motion_s, 0.0) << e.template_id;
    EXPECT_LT(e.first_motion_s, 0.5) << e.template_id << ": it starts at once";
    EXPECT_TRUE(e.first_motion_rule == "target" || e.first_motion_rule == "speed")
        << e.first_motion_rule;
  }
  EXPECT_EQ(r.cue.reactions, 0);
  ASSERT_EQ(r.failures.size(), 1u) << "failure_gifs = 1";
  EXPECT_FALSE(r.failures.front().frames.empty()) << "replayed with cameras for its GIF";
}

// With a speech bank the suite adds adversarial_speech (utterances into the microphone): the
// expert never starts there, a policy that moves at once does; without one the report says
// speech was left out.
TEST(BellSuiteEval, SpeechIsAnAdversarialClassWithASpeechBank) {
  {
    SuiteEvalConfig cfg = bell_config();
    cfg.episodes_per_template = 1;
    const SuiteResult r = run_suite_expert(cfg);
    ASSERT_EQ(r.notes.size(), 1u);
    const std::filesystem::path dir = vla::testing::fresh_dir("bell_suite_no_speech");
    write_suite_report(dir, r, "expert");
    EXPECT_NE(read(dir / "report.md").find("adversarial_speech left out"), std::string::npos);
  }
  if (!vla::testing::speech_bank_available()) GTEST_SKIP() << "espeak-ng is not installed";
  SuiteEvalConfig cfg = bell_config();
  cfg.speech_bank = vla::testing::small_speech_bank("bell_eval_speech_bank");
  const SuiteResult expert = run_suite_expert(cfg);
  ASSERT_EQ(expert.categories.size(), 4 + adversarial_classes() + 1);
  EXPECT_TRUE(expert.notes.empty());
  auto speech_false_starts = [](const SuiteResult& r) {
    for (const RateResult& f : r.cue.false_starts) {
      if (f.group == "adversarial_speech") return f;
    }
    ADD_FAILURE() << "no adversarial_speech row";
    return RateResult{};
  };
  const RateResult e = speech_false_starts(expert);
  EXPECT_EQ(e.episodes, 1);
  EXPECT_EQ(e.count, 0);
  const SuiteResult impatient =
      run_suite_gated_expert([](const Observation&) { return true; }, "impatient", cfg);
  const RateResult i = speech_false_starts(impatient);
  EXPECT_EQ(i.episodes, 1);
  EXPECT_EQ(i.count, 1);
}

TEST(BellSuiteEval, TheDetectorBaselineStartsOnlyWhenItHearsTheBell) {
  const SuiteResult r = run_suite_bell_detector(bell_config());
  EXPECT_EQ(r.driver, "detector");
  EXPECT_EQ(r.cue.positive_false_starts.count, 0) << "no bell, no detection, no motion";
  EXPECT_EQ(r.cue.reactions, 2) << "it heard both bells";
  EXPECT_GT(r.cue.reaction_median_s, 0.0);
  EXPECT_LT(r.cue.reaction_p90_s, 1.0);
  EXPECT_EQ(r.cue.positive_success.count, 2);
  // Its false alarms are measured, whatever they are; the report has a row per class.
  EXPECT_EQ(r.cue.false_starts.size(), r.categories.size());
}

}  // namespace
}  // namespace vla::eval
