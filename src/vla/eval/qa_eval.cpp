#include "vla/eval/qa_eval.h"

#include <algorithm>
#include <cctype>

#include "vla/core/error.h"
#include "vla/core/image.h"
#include "vla/data/qa_dataset.h"

namespace vla::eval {

void QaEvalConfig::validate() const {
  if (max_rows < 0) throw Error(ErrorCategory::kBadConfig, "qa eval: max_rows must be >= 0");
  if (max_tokens < 1) throw Error(ErrorCategory::kBadConfig, "qa eval: max_tokens must be >= 1");
}

std::string normalize_answer(const std::string& text) {
  std::string out;
  bool space = false;
  for (unsigned char c : text) {
    if (std::isspace(c)) {
      space = !out.empty();
      continue;
    }
    if (space) out.push_back(' ');
    space = false;
    out.push_back(static_cast<char>(std::tolower(c)));
  }
  if (!out.empty() && out.back() == '.') out.pop_back();
  return out;
}

std::string question_kind(const std::string& question) {
  std::string words = normalize_answer(question);
  std::size_t cut = words.find(' ');
  if (cut != std::string::npos) cut = words.find(' ', cut + 1);
  words = words.substr(0, cut);
  words.erase(std::remove_if(words.begin(), words.end(),
                             [](unsigned char c) { return !(std::isalnum(c) || c == ' '); }),
              words.end());
  return words;
}

QaEvalResult run_qa_eval(const policy::Policy& policy, const std::filesystem::path& qa_dir,
                         const QaEvalConfig& config,
                         const std::function<void(int done, int total)>& on_row) {
  config.validate();
  const auto csv = qa_dir / data::kQaCsvName;
  if (!std::filesystem::exists(csv)) {
    throw Error(ErrorCategory::kBadFile, "qa eval: " + csv.string() + " does not exist");
  }
  std::vector<data::QaRecord> rows = data::read_qa_csv(csv);
  if (config.max_rows > 0 && rows.size() > static_cast<std::size_t>(config.max_rows)) {
    rows.resize(static_cast<std::size_t>(config.max_rows));
  }
  const std::string camera =
      policy.config().cameras.empty() ? "front" : policy.config().cameras.front();
  QaEvalResult result;
  result.qa_dir = qa_dir;
  int done = 0;
  for (const auto& row : rows) {
    Observation obs;
    obs.images[camera] = to_rgb(read_png(qa_dir / data::kQaImageDir / row.image_file_name));
    obs.instruction = row.question;
    // A QA row has no robot state, but a policy with a state input (tabletop: 6 joints + the
    // gripper) needs one to encode its prefix; zeros keep the answer a function of image + text.
    obs.state.assign(static_cast<std::size_t>(policy.config().state_dim), 0.0);
    QaSample s{row.image_file_name, row.question, row.answer, policy.answer(obs, config.max_tokens),
               false};
    s.correct = normalize_answer(s.prediction) == normalize_answer(s.answer);
    for (QaAccuracy* a : {&result.overall, &result.per_kind[question_kind(row.question)]}) {
      ++a->n;
      a->correct += s.correct ? 1 : 0;
    }
    result.samples.push_back(std::move(s));
    if (on_row) on_row(++done, static_cast<int>(rows.size()));
  }
  return result;
}

}  // namespace vla::eval
