// Audio-text retrieval metrics of seed 003 §4.1.1 (stage 1's validation): in-batch Recall@k (the
// model must find a clip's own caption among the batch's captions) and the cosine similarities of
// positive and negative pairs (Figure 1), plus a 2-D PCA of both embedding sets (Figure 2's role).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace vla::train {

struct RetrievalMetrics {
  double recall_at_1 = 0.0;  // audio -> text, fraction of queries whose caption ranks first
  double recall_at_5 = 0.0;  // ... within the first five
  std::int64_t queries = 0;
  std::int64_t batch_size = 0;
  std::vector<double> positive_cosines;  // one per query: its own pair
  std::vector<double> negative_cosines;  // every other pair in its batch
};

// audio, text [N, D] (row i of each is one pair; normalised here). The rows are cut into
// consecutive batches of batch_size (a shorter last batch is dropped, so every query has the
// same number of candidates). Ties count against the query (its caption must score strictly
// higher than a candidate to beat it). Throws vla::Error (kInvalidArgument) when the shapes
// differ or N < batch_size.
RetrievalMetrics in_batch_retrieval(const torch::Tensor& audio, const torch::Tensor& text,
                                    std::int64_t batch_size = 64);

// Rows of x [N, D] projected on their first two principal components -> [N, 2].
torch::Tensor pca_2d(const torch::Tensor& x);

}  // namespace vla::train
