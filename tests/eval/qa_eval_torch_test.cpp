// Visual QA accuracy: exact match after normalisation, grouping by question kind, the report's
// QA section, and clear failures for a missing QA set. The policy is tiny and untrained; the
// QA set is made so that one answer is the policy's own greedy output and one is not.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/temp_dir.h"
#include "tests/support/tiny_policy.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/data/qa_dataset.h"
#include "vla/eval/qa_eval.h"
#include "vla/eval/report.h"

namespace vla::eval {
namespace {

namespace fs = std::filesystem;

TEST(QaEval, NormalisesAnswersAndQuestionKinds) {
  EXPECT_EQ(normalize_answer("  On the LEFT,  about 2 metres away. "),
            "on the left, about 2 metres away");
  EXPECT_EQ(normalize_answer("yes"), "yes");
  EXPECT_EQ(question_kind("Where is the ball?"), "where is");
  EXPECT_EQ(question_kind("How far away is the trash bin?"), "how far");
  EXPECT_EQ(question_kind("Colour?"), "colour");
}

TEST(QaEval, CountsExactMatchesPerKind) {
  auto policy = testing::tiny_policy("json");
  const fs::path dir = testing::fresh_dir("qa_ok");
  Image img(16, 16, 4);  // RGBA on purpose: the evaluator converts to RGB
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<uint8_t>(i);
  write_png(dir / data::kQaImageDir / "qa_000000.png", img);
  Observation obs;
  obs.images["front"] = to_rgb(img);
  obs.instruction = "Where is the ball?";
  const std::string own = policy->answer(obs);
  data::write_qa_csv(dir / data::kQaCsvName,
                     {{"qa_000000.png", "Where is the ball?", own.empty() ? "x" : own + "  "},
                      {"qa_000000.png", "Is there a bin?", own + " certainly not"}});
  const QaEvalResult r = run_qa_eval(*policy, dir, QaEvalConfig{});
  ASSERT_EQ(r.samples.size(), 2u);
  EXPECT_EQ(r.overall.n, 2);
  EXPECT_EQ(r.overall.correct, own.empty() ? 0 : 1);
  EXPECT_EQ(r.per_kind.at("is there").correct, 0);
  EXPECT_EQ(r.per_kind.at("where is").n, 1);

  EvalRun run;
  run.qa = r;
  const auto j = results_json(run);
  EXPECT_EQ(j.at("qa").at("rows"), 2);
  EXPECT_DOUBLE_EQ(j.at("qa").at("exact_match_accuracy").get<double>(), r.overall.accuracy());
  const fs::path out = testing::fresh_dir("qa_report");
  write_report(out, run);
  EXPECT_NE(read_file(out / "report.md").find("Visual question answering"), std::string::npos);

  QaEvalConfig one;
  one.max_rows = 1;
  EXPECT_EQ(run_qa_eval(*policy, dir, one).overall.n, 1);
}

// A QA row has no robot state; a policy with a state input (the arm worlds') still answers it,
// with the state that the image and question do not depend on (zeros), as the greedy answer to
// the same observation with a zero state.
TEST(QaEval, PolicyWithStateAnswersRowsWithoutState) {
  policy::PolicyConfig config = testing::tiny_eval_config("flow");
  config.state_dim = 7;  // the tabletop arm's 6 joints + gripper
  auto policy =
      policy::Policy::create(config, testing::cached_command_tokenizer_json(), /*seed=*/0);
  policy->model()->eval();
  const fs::path dir = testing::fresh_dir("qa_state");
  Image img(16, 16, 3);
  write_png(dir / data::kQaImageDir / "qa_000000.png", img);
  Observation obs;
  obs.images[policy->config().cameras.empty() ? "front" : policy->config().cameras.front()] = img;
  obs.instruction = "Describe the scene.";
  obs.state.assign(static_cast<std::size_t>(policy->config().state_dim), 0.0);
  const std::string own = policy->answer(obs);
  data::write_qa_csv(dir / data::kQaCsvName,
                     {{"qa_000000.png", "Describe the scene.", own.empty() ? "x" : own}});
  const QaEvalResult r = run_qa_eval(*policy, dir, QaEvalConfig{});
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].prediction, own);
  EXPECT_EQ(r.per_kind.at("describe the").n, 1);
}

TEST(QaEval, MissingSetNamesTheFile) {
  auto policy = testing::tiny_policy("json");
  const fs::path dir = testing::fresh_dir("qa_missing");
  try {
    run_qa_eval(*policy, dir, QaEvalConfig{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("qa.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vla::eval
