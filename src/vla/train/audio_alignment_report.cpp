#include "vla/train/audio_alignment_report.h"

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>

#include "vla/core/file_io.h"
#include "vla/core/image.h"
#include "vla/core/plot.h"
#include "vla/train/audio_retrieval.h"

namespace vla::train {
namespace {

using audio::SoundKind;

// Density (fraction per bin) of values over [-1, 1], as a line for the chart.
plot::Series density(const std::string& label, const std::vector<double>& values, int bins) {
  plot::Series s{label, {}, {}};
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  for (double v : values) {
    const int b = std::clamp(static_cast<int>((v + 1.0) / 2.0 * bins), 0, bins - 1);
    counts[static_cast<std::size_t>(b)] += 1.0;
  }
  for (int b = 0; b < bins; ++b) {
    s.x.push_back(-1.0 + (b + 0.5) * 2.0 / bins);
    s.y.push_back(values.empty() ? 0.0 : counts[static_cast<std::size_t>(b)] / values.size());
  }
  return s;
}

// PCA of single-label clips' audio embeddings (dots) and their captions' embeddings (crosses),
// one colour per class, for up to eight classes (the palette's size).
void write_pca(const torch::Tensor& audio, const torch::Tensor& text, const ClipPool& pool,
               const std::string& title, const std::filesystem::path& path) {
  std::map<SoundKind, int> colour;
  std::vector<std::int64_t> rows;
  for (std::size_t i = 0; i < pool.label_sets.size(); ++i) {
    if (pool.label_sets[i].size() != 1) continue;
    const SoundKind k = pool.label_sets[i][0];
    if (!colour.count(k)) {
      if (colour.size() == 8) continue;
      colour.emplace(k, static_cast<int>(colour.size()));
    }
    rows.push_back(static_cast<std::int64_t>(i));
  }
  if (rows.size() < 2) return;
  const torch::Tensor idx = torch::tensor(rows, torch::kInt64);
  namespace F = torch::nn::functional;
  const auto norm = F::NormalizeFuncOptions().dim(1);
  const torch::Tensor both = torch::cat(
      {F::normalize(audio.index({idx}), norm), F::normalize(text.index({idx}), norm)}, 0);
  const torch::Tensor xy = pca_2d(both);
  plot::ScatterChart chart{title, "PC 1", "PC 2", {}};
  std::map<std::pair<SoundKind, bool>, std::size_t> series;
  const auto n = static_cast<std::int64_t>(rows.size());
  for (std::int64_t r = 0; r < 2 * n; ++r) {
    const bool is_text = r >= n;
    const SoundKind k =
        pool.label_sets[static_cast<std::size_t>(rows[static_cast<std::size_t>(r % n)])][0];
    auto [it, fresh] = series.emplace(std::make_pair(k, is_text), chart.series.size());
    if (fresh) {
      plot::ScatterSeries s;
      s.label = audio::to_string(k) + (is_text ? " (text)" : " (audio)");
      s.marker = is_text ? plot::Marker::kCross : plot::Marker::kDot;
      s.colour = colour.at(k);
      chart.series.push_back(s);
    }
    chart.series[it->second].x.push_back(xy[r][0].item<double>());
    chart.series[it->second].y.push_back(xy[r][1].item<double>());
  }
  write_png(path, plot::render_scatter(chart, 900, 700));
}

std::string label_list(const std::vector<SoundKind>& labels) {
  std::string s;
  for (SoundKind k : labels) s += (s.empty() ? "" : ", ") + audio::to_string(k);
  return s;
}

}  // namespace

AlignmentSplitScores evaluate_alignment(AudioTextModel& model, const AlignmentEvalInput& in,
                                        const text::Tokenizer& tok,
                                        const std::vector<text::TokenId>& anchor, text::TokenId end,
                                        const std::string& anchor_text, std::int64_t caption_clips,
                                        const std::filesystem::path& out) {
  model->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor a =
      in_batches(in.frames, 64, [&](const torch::Tensor& f) { return model->audio_embedding(f); });
  const torch::Tensor t = in_batches(
      in.caption_ids, 64, [&](const torch::Tensor& ids) { return model->text_embedding(ids); });
  const RetrievalMetrics r = in_batch_retrieval(a, t, 64);
  AlignmentSplitScores s;
  s.recall_at_1 = r.recall_at_1;
  s.recall_at_5 = r.recall_at_5;
  s.queries = r.queries;
  for (double v : r.positive_cosines) s.positive_cosine_mean += v / r.positive_cosines.size();
  for (double v : r.negative_cosines) s.negative_cosine_mean += v / r.negative_cosines.size();

  plot::LineChart chart{"audio-text cosine, " + in.split + " (in-batch 64)",
                        "cosine similarity",
                        "fraction of pairs",
                        {density("positive pairs", r.positive_cosines, 50),
                         density("negative pairs", r.negative_cosines, 50)}};
  write_png(out / (in.split + "_cosines.png"), plot::render_line_chart(chart));
  write_pca(a, t, *in.pool, "audio (dots) vs text (crosses) embeddings, " + in.split,
            out / (in.split + "_pca.png"));

  std::ostringstream md;
  md << "| # | ground truth | generated after \"" << anchor_text
     << "\" | labels |\n|---|---|---|---|\n";
  std::int64_t named = 0, named_right = 0, wanted = 0, found = 0;
  const std::int64_t n = std::min<std::int64_t>(caption_clips, in.frames.size(0));
  for (std::int64_t i = 0; i < n; ++i) {
    const std::string text =
        tok.decode(model->generate(in.frames.slice(0, i, i + 1), anchor, end, 32));
    const auto& labels = in.pool->label_sets[static_cast<std::size_t>(i)];
    for (SoundKind k : labels) {
      ++wanted;
      found += text.find(audio::sound_phrase(k)) != std::string::npos;
    }
    for (SoundKind k : audio::all_sound_kinds()) {
      if (text.find(audio::sound_phrase(k)) == std::string::npos) continue;
      ++named;
      named_right += std::find(labels.begin(), labels.end(), k) != labels.end();
    }
    if (i < 10) {
      md << "| " << i << " | " << in.pool->captions[static_cast<std::size_t>(i)] << " | "
         << anchor_text << text << " | " << label_list(labels) << " |\n";
    }
  }
  s.caption_label_recall = wanted ? static_cast<double>(found) / wanted : 0.0;
  s.caption_label_precision = named ? static_cast<double>(named_right) / named : 0.0;
  md << "\nOver the first " << n << " clips: label recall " << s.caption_label_recall
     << ", precision " << s.caption_label_precision << ".\n";
  write_file_atomic(out / (in.split + "_captions.md"), md.str());
  return s;
}

}  // namespace vla::train
