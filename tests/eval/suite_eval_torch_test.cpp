// Benchmark suites in closed loop (eval/suite_eval.h): the tabletop "instruct" suite with the
// scripted expert (its sanity check) and with a tiny untrained checkpoint of the tabletop's
// shape, and the report they write.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/core/error.h"
#include "vla/eval/suite_eval.h"
#include "vla/eval/suite_report.h"

namespace vla::eval {
namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

SuiteEvalConfig smoke_config() {
  SuiteEvalConfig cfg;
  cfg.world = "tabletop";
  cfg.suite = "instruct";
  cfg.episodes_per_template = 1;
  cfg.templates_per_category = 1;  // one episode per category
  cfg.image_width = cfg.image_height = 16;
  return cfg;
}

TEST(SuiteEval, ExpertSucceedsInEveryCategoryAndTheReportSaysSo) {
  const SuiteResult r = run_suite_expert(smoke_config());
  ASSERT_EQ(r.categories.size(), 9u);
  ASSERT_EQ(r.episodes.size(), 9u);
  EXPECT_EQ(r.driver, "expert");
  EXPECT_EQ(r.interface, "joint_position");
  for (const CategoryResult& c : r.categories) {
    EXPECT_EQ(c.episodes, 1) << c.category;
    EXPECT_EQ(c.templates, 1) << c.category;
    EXPECT_LE(c.success_ci.lo, c.success_rate());
    EXPECT_GE(c.success_ci.hi, c.success_rate());
  }
  EXPECT_EQ(r.overall.category, "all");
  EXPECT_GE(r.overall.successes, 8) << "the expert executes the resolved task";
  for (const SuiteEpisodeResult& e : r.episodes) {
    EXPECT_EQ(e.rejected, 0);
    EXPECT_FALSE(e.instruction.empty());
    EXPECT_EQ(e.held_out, e.category == "held_out_paraphrase");
    // The expert's episodes pass every stage of the first step on the way to success.
    if (!e.success) continue;
    ASSERT_GE(e.subgoals.size(), 2u) << e.template_id;
    EXPECT_EQ(e.subgoals.front().name, "reached");
    EXPECT_LE(e.subgoals.front().value, 0.03);
    for (const sim::Subgoal& g : e.subgoals) EXPECT_TRUE(g.done) << e.template_id << " " << g.name;
  }
  ASSERT_FALSE(r.overall.subgoals.empty());
  EXPECT_EQ(r.overall.subgoals.front().group, "reached");
  EXPECT_EQ(r.overall.subgoals.front().episodes, 9);

  const std::filesystem::path dir = vla::testing::fresh_dir("suite_eval_expert");
  const auto files = write_suite_report(dir, r, "expert");
  ASSERT_FALSE(files.empty());
  EXPECT_EQ(files.front().filename(), "results.json");
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "results.json"));
  EXPECT_EQ(j["format"], "libvla-suite");
  EXPECT_EQ(j["world"], "tabletop");
  EXPECT_EQ(j["suite"], "instruct");
  EXPECT_EQ(j["template_count"], 9);
  ASSERT_EQ(j["categories"].size(), 9u);
  EXPECT_EQ(j["categories"][0]["category"], "atomic");
  EXPECT_EQ(j["categories"][0]["success_ci95"].size(), 2u);
  EXPECT_EQ(j["episodes"].size(), 9u);
  EXPECT_EQ(j["overall"]["episodes"], 9);
  const std::string md = read_text(dir / "report.md");
  for (const char* row : {"| atomic |", "| negation |", "| tool_use |", "| subtask |",
                          "| novel_combination |", "| held_out_paraphrase |", "| all |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
  EXPECT_NE(md.find("## Subgoals"), std::string::npos) << md;
  EXPECT_NE(md.find("| category | reached | grasped | placed |"), std::string::npos) << md;
  EXPECT_EQ(j["episodes"][0]["subgoals"][0]["name"], "reached");
  EXPECT_EQ(j["overall"]["subgoals"][0]["episodes"], 9);
}

TEST(SuiteEval, TinyTabletopCheckpointRunsAndItsFailuresGetGifs) {
  const std::filesystem::path ckpt = vla::testing::fresh_dir("suite_eval_tiny_tabletop");
  auto created = policy::Policy::create(bench::tiny_tabletop_config(),
                                        testing::cached_command_tokenizer_json());
  created->model()->eval();
  created->save(ckpt);
  const auto policy = policy::Policy::load(ckpt);
  SuiteEvalConfig cfg = smoke_config();
  cfg.image_width = cfg.image_height = 32;
  cfg.max_steps = 3;  // an untrained policy only has to run, not succeed
  cfg.failure_gifs = 2;
  int progress = 0;
  const SuiteResult r =
      run_suite_policy(*policy, cfg, [&](int done, int total, const SuiteEpisodeResult&) {
        progress = done;
        EXPECT_EQ(total, 9);
      });
  EXPECT_EQ(progress, 9);
  ASSERT_EQ(r.episodes.size(), 9u);
  EXPECT_EQ(r.driver, "flow");
  int failed = 0;
  for (const SuiteEpisodeResult& e : r.episodes) {
    EXPECT_LE(e.steps, 3);
    failed += e.success ? 0 : 1;
    // Three steps from home: nowhere near any object, nothing lifted.
    ASSERT_GE(e.subgoals.size(), 2u) << e.template_id;
    EXPECT_FALSE(e.subgoals[0].done) << e.template_id;
    EXPECT_GT(e.subgoals[0].value, 0.03) << e.template_id;
    EXPECT_FALSE(e.subgoals[1].done) << e.template_id;
  }
  ASSERT_EQ(r.failures.size(), std::min(failed, 2));
  for (const FailureClip& f : r.failures) {
    EXPECT_FALSE(f.frames.empty());
    EXPECT_EQ(f.frames[0].width, 64);  // overhead | front
  }
  const std::filesystem::path dir = vla::testing::fresh_dir("suite_eval_tiny_report");
  write_suite_report(dir, r, ckpt.string());
  for (const FailureClip& f : r.failures) {
    EXPECT_TRUE(std::filesystem::exists(dir / "failures" / r.episodes[f.episode].gif));
  }
  // A JSON-command policy cannot drive the arm; an unknown suite is a config error.
  EXPECT_THROW(run_suite_policy(*testing::tiny_policy("json"), cfg), Error);
  cfg.suite = "simpler";
  EXPECT_THROW(run_suite_expert(cfg), Error);
}

// --think: the episodes think before acting, and the report says what each first answered.
TEST(SuiteEval, ThinkingEpisodesReportTheirFirstResponse) {
  const auto policy = policy::Policy::create(bench::tiny_tabletop_config(),
                                             testing::cached_command_tokenizer_json());
  policy->model()->eval();
  SuiteEvalConfig cfg = smoke_config();
  cfg.categories = {"atomic", "context"};
  cfg.max_steps = 2;
  cfg.failure_gifs = 0;
  cfg.think = true;
  cfg.think_every = 3;
  const SuiteResult r = run_suite_policy(*policy, cfg);
  ASSERT_EQ(r.episodes.size(), 2u);
  const nlohmann::json j = suite_results_json(r, "tiny");
  EXPECT_TRUE(j["config"]["think"].get<bool>());
  EXPECT_NO_THROW(j.dump());  // an untrained answer's stray bytes arrive as valid UTF-8
  for (std::size_t i = 0; i < r.episodes.size(); ++i) {
    ASSERT_TRUE(j["episodes"][i].contains("thought"));
    // The untrained policy's greedy answer to the episode's instruction, whatever it says.
    EXPECT_EQ(j["episodes"][i]["thought"], r.episodes[i].thought);
  }
  EXPECT_EQ(run_suite_policy(*policy, cfg).episodes[1].thought, r.episodes[1].thought);
  cfg.think = false;
  EXPECT_FALSE(suite_results_json(run_suite_policy(*policy, cfg), "tiny")["episodes"][0].contains(
      "thought"));
  cfg.think = true;
  cfg.think_every = 0;
  EXPECT_THROW(run_suite_policy(*policy, cfg), Error);
  cfg.think_every = 1;
  cfg.latent_every = 0;
  EXPECT_THROW(run_suite_policy(*policy, cfg), Error);
  cfg.latent_every = 4;  // caching runs: a suite with it
  EXPECT_EQ(run_suite_policy(*policy, cfg).episodes.size(), 2u);
}

// A policy that reads an optional camera (the tabletop's wrist) gets it rendered, and its
// failure GIFs show it beside the other views; a camera the world lacks is a config error.
TEST(SuiteEval, PolicyWithAWristCameraGetsItRendered) {
  policy::PolicyConfig c = bench::tiny_tabletop_config();
  c.cameras = {"overhead", "wrist"};
  c.validate();
  const auto policy = policy::Policy::create(c, testing::cached_command_tokenizer_json());
  policy->model()->eval();
  SuiteEvalConfig cfg = smoke_config();
  cfg.categories = {"atomic"};
  cfg.max_steps = 2;
  cfg.failure_gifs = 1;
  const SuiteResult r = run_suite_policy(*policy, cfg);
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_EQ(r.episodes[0].steps, 2);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].frames.at(0).width, 3 * 16);  // overhead | front | wrist
  cfg.extra_cameras = {"periscope"};
  EXPECT_THROW(run_suite_policy(*policy, cfg), Error);
}

// A policy with an auxiliary readout, on observations that carry the privileged targets, has
// its readout measured on the frames it brings about: one error per target per episode (the
// mean of the calls'), the same seeds giving the same figures, in the JSON and the markdown;
// without the targets in the observation there is nothing to measure.
TEST(SuiteEval, AuxiliaryReadoutErrorIsMeasuredOnThePolicysOwnFrames) {
  policy::PolicyConfig c = bench::tiny_tabletop_config();
  c.aux_state_dims = 8;  // TabletopEnv::kPrivilegedStateDim
  c.validate();
  const auto policy = policy::Policy::create(c, testing::cached_command_tokenizer_json());
  policy->model()->eval();
  SuiteEvalConfig cfg = smoke_config();
  cfg.categories = {"atomic", "attribute"};
  cfg.max_steps = 3;
  cfg.failure_gifs = 0;
  EXPECT_TRUE(run_suite_policy(*policy, cfg).episodes.at(0).readout_error.empty());
  cfg.env_settings["privileged_state"] = 1;
  const SuiteResult r = run_suite_policy(*policy, cfg);
  ASSERT_EQ(r.episodes.size(), 2u);
  for (const SuiteEpisodeResult& e : r.episodes) {
    ASSERT_EQ(e.readout_error.size(), 8u);
    for (double v : e.readout_error) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GE(v, 0.0);
    }
    // An untrained readout is not exact: its object x/y estimate misses somewhere.
    EXPECT_GT(e.readout_error[0] + e.readout_error[1], 1e-6);
  }
  EXPECT_EQ(run_suite_policy(*policy, cfg).episodes[1].readout_error, r.episodes[1].readout_error);
  const nlohmann::json j = suite_results_json(r, "tiny");
  ASSERT_EQ(j["readout_error"].size(), 8u);
  EXPECT_NEAR(j["readout_error"][3].get<double>(),
              (r.episodes[0].readout_error[3] + r.episodes[1].readout_error[3]) / 2, 1e-12);
  EXPECT_EQ(j["episodes"][0]["readout_error"].get<std::vector<double>>(),
            r.episodes[0].readout_error);
  const std::string md = suite_markdown(r, "tiny");
  EXPECT_NE(md.find("Auxiliary readout on the policy's own frames"), std::string::npos);
  EXPECT_NE(md.find("| episodes | target 0 |"), std::string::npos);
  EXPECT_NE(md.find("\n|---|---|---|---|---|---|---|---|---|\n| all |"), std::string::npos);
}

}  // namespace
}  // namespace vla::eval
