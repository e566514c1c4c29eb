// The figures of stage-1 alignment (seed 003 §4.1) for one held-out split: Recall@k, cosine
// histograms, a PCA of audio vs text embeddings and generated captions. Internal to
// audio_alignment.cpp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vla/text/tokenizer.h"
#include "vla/train/audio_alignment.h"
#include "vla/train/audio_text_model.h"

namespace vla::train {

struct AlignmentEvalInput {
  const ClipPool* pool = nullptr;
  torch::Tensor frames;       // [N, T', E] of pool
  torch::Tensor caption_ids;  // [N, T] -1 padded
  std::string split;          // "held_out_clips" ... (file names and titles)
};

// Scores the split and writes <split>_cosines.png, <split>_pca.png, <split>_captions.md to
// `out`. `caption_clips` clips get a generated caption (label recall/precision over them).
AlignmentSplitScores evaluate_alignment(AudioTextModel& model, const AlignmentEvalInput& input,
                                        const text::Tokenizer& tokenizer,
                                        const std::vector<text::TokenId>& anchor, text::TokenId end,
                                        const std::string& anchor_text, std::int64_t caption_clips,
                                        const std::filesystem::path& out);

}  // namespace vla::train
