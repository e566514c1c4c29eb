#include "vla/train/audio_retrieval.h"

#include <string>

#include "vla/core/error.h"

namespace vla::train {

RetrievalMetrics in_batch_retrieval(const torch::Tensor& audio, const torch::Tensor& text,
                                    std::int64_t batch_size) {
  if (audio.dim() != 2 || text.dim() != 2 || audio.sizes() != text.sizes()) {
    throw_invalid_argument("in_batch_retrieval: audio and text must both be [N, D] of one shape");
  }
  if (batch_size < 2 || audio.size(0) < batch_size) {
    throw_invalid_argument("in_batch_retrieval: need at least batch_size (" +
                           std::to_string(batch_size) + ") pairs, got " +
                           std::to_string(audio.size(0)));
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::nn::functional::normalize(
      audio.to(torch::kFloat64), torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor t = torch::nn::functional::normalize(
      text.to(torch::kFloat64), torch::nn::functional::NormalizeFuncOptions().dim(1));
  RetrievalMetrics m;
  m.batch_size = batch_size;
  std::int64_t hits1 = 0, hits5 = 0;
  const std::int64_t batches = audio.size(0) / batch_size;
  for (std::int64_t b = 0; b < batches; ++b) {
    const auto rows = torch::indexing::Slice(b * batch_size, (b + 1) * batch_size);
    const torch::Tensor sim = torch::matmul(a.index({rows}), t.index({rows}).t()).contiguous();
    const double* s = sim.data_ptr<double>();
    for (std::int64_t i = 0; i < batch_size; ++i) {
      const double own = s[i * batch_size + i];
      std::int64_t better_or_equal = 0;  // rank of the own caption = 1 + this
      for (std::int64_t j = 0; j < batch_size; ++j) {
        if (j == i) continue;
        const double other = s[i * batch_size + j];
        if (other >= own) ++better_or_equal;
        m.negative_cosines.push_back(other);
      }
      m.positive_cosines.push_back(own);
      hits1 += better_or_equal < 1;
      hits5 += better_or_equal < 5;
    }
  }
  m.queries = batches * batch_size;
  m.recall_at_1 = static_cast<double>(hits1) / static_cast<double>(m.queries);
  m.recall_at_5 = static_cast<double>(hits5) / static_cast<double>(m.queries);
  return m;
}

torch::Tensor pca_2d(const torch::Tensor& x) {
  if (x.dim() != 2 || x.size(0) < 2) throw_invalid_argument("pca_2d: need [N >= 2, D] rows");
  torch::NoGradGuard no_grad;
  const torch::Tensor centred = x.to(torch::kFloat64) - x.to(torch::kFloat64).mean(0, true);
  // Eigenvectors of the D x D covariance; eigh returns ascending eigenvalues.
  const torch::Tensor cov = torch::matmul(centred.t(), centred) / static_cast<double>(x.size(0));
  auto [values, vectors] = torch::linalg::eigh(cov, "L");
  const std::int64_t d = vectors.size(1);
  const torch::Tensor top =
      vectors
          .index({torch::indexing::Slice(),
                  torch::indexing::Slice(std::max<std::int64_t>(0, d - 2), d)})
          .flip(1);
  torch::Tensor projected = torch::matmul(centred, top);
  if (projected.size(1) < 2) projected = torch::cat({projected, torch::zeros_like(projected)}, 1);
  return projected.to(torch::kFloat32);
}

}  // namespace vla::train
