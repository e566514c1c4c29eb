// Visual question answering accuracy of a policy's backbone on a scene QA set (data/qa_dataset.h):
// the stage-1 skill of the seed-001 recipe, measured before and after stage-2 fine-tuning to
// answer the catastrophic-forgetting question (seed 002).
//
// Each row's image + question go through Policy::answer (greedy); the answer counts as correct
// when it equals the row's answer after normalisation (trimmed, lower-case, runs of spaces
// collapsed, a trailing full stop dropped). Rows are grouped by question kind — the question's
// first two words ("where is", "how far", "what colour", "is there", ...) — so a report shows
// which skills survive.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vla/policy/policy.h"

namespace vla::eval {

struct QaEvalConfig {
  int max_rows = 0;  // > 0: only the first max_rows rows
  std::int64_t max_tokens = 48;
  void validate() const;  // throws kBadConfig naming the field
};

struct QaSample {
  std::string image_file_name, question, answer, prediction;
  bool correct = false;
};

struct QaAccuracy {
  int n = 0, correct = 0;
  double accuracy() const { return n > 0 ? static_cast<double>(correct) / n : 0.0; }
};

struct QaEvalResult {
  std::filesystem::path qa_dir;
  std::vector<QaSample> samples;
  QaAccuracy overall;
  std::map<std::string, QaAccuracy> per_kind;
};

// The normalised form used for the exact-match test.
std::string normalize_answer(const std::string& text);
// The first two words of a question, lower-case ("Where is the ball?" -> "where is").
std::string question_kind(const std::string& question);

// Throws vla::Error naming the file for a missing or malformed qa.csv or an unreadable image,
// and (invalid argument) for a policy without a tokenizer.
QaEvalResult run_qa_eval(const policy::Policy& policy, const std::filesystem::path& qa_dir,
                         const QaEvalConfig& config,
                         const std::function<void(int done, int total)>& on_row = {});

}  // namespace vla::eval
