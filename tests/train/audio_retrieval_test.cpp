// In-batch Recall@k and the PCA of stage-1 alignment (train/audio_retrieval.h).
#include "vla/train/audio_retrieval.h"

#include <gtest/gtest.h>

#include "vla/core/error.h"

namespace vla::train {
namespace {

TEST(AudioRetrieval, IdenticalPairsAreAllFoundFirst) {
  torch::manual_seed(0);
  const torch::Tensor x = torch::randn({128, 16});
  const RetrievalMetrics m = in_batch_retrieval(x, x * 3.0, 64);  // scale does not matter
  EXPECT_EQ(m.queries, 128);
  EXPECT_DOUBLE_EQ(m.recall_at_1, 1.0);
  EXPECT_DOUBLE_EQ(m.recall_at_5, 1.0);
  EXPECT_EQ(m.positive_cosines.size(), 128u);
  EXPECT_EQ(m.negative_cosines.size(), 128u * 63u);
  EXPECT_NEAR(m.positive_cosines[0], 1.0, 1e-9);
}

TEST(AudioRetrieval, UnrelatedPairsScoreNearChance) {
  torch::manual_seed(1);
  const RetrievalMetrics m =
      in_batch_retrieval(torch::randn({64 * 20, 32}), torch::randn({64 * 20, 32}), 64);
  EXPECT_LT(m.recall_at_1, 0.05);  // chance 1/64
  EXPECT_GT(m.recall_at_5, 0.03);  // chance 5/64 = 0.078
  EXPECT_LT(m.recall_at_5, 0.15);
}

TEST(AudioRetrieval, RankIsCountedPerQueryAndTiesCountAgainst) {
  // Batch of 8 one-hot pairs, except that caption 1 is a copy of caption 0: query 0 ties with
  // candidate 1 (rank 2), query 1's own caption scores 0 like all seven others (rank 8), the
  // other six rank first.
  torch::Tensor audio = torch::zeros({8, 8});
  for (int i = 0; i < 8; ++i) audio[i][i] = 1.0;
  torch::Tensor text = audio.clone();
  text[1] = text[0];
  const RetrievalMetrics m = in_batch_retrieval(audio, text, 8);
  EXPECT_NEAR(m.recall_at_1, 6.0 / 8.0, 1e-12);
  EXPECT_NEAR(m.recall_at_5, 7.0 / 8.0, 1e-12);
}

TEST(AudioRetrieval, ShorterLastBatchIsDroppedAndBadShapesThrow) {
  const torch::Tensor x = torch::randn({100, 4});
  EXPECT_EQ(in_batch_retrieval(x, x, 64).queries, 64);
  EXPECT_THROW(in_batch_retrieval(x, torch::randn({100, 5}), 64), Error);
  EXPECT_THROW(in_batch_retrieval(x.slice(0, 0, 10), x.slice(0, 0, 10), 64), Error);
}

TEST(AudioRetrieval, PcaFindsTheDirectionOfLargestSpread) {
  torch::manual_seed(2);
  // Points spread 10x along (1, 1, 0, 0) / sqrt 2 and 1x along e3.
  const torch::Tensor t = torch::randn({200, 1}) * 10.0, s = torch::randn({200, 1});
  torch::Tensor x = torch::zeros({200, 4});
  x.index_put_({torch::indexing::Slice(), 0}, (t / std::sqrt(2.0)).squeeze(1));
  x.index_put_({torch::indexing::Slice(), 1}, (t / std::sqrt(2.0)).squeeze(1));
  x.index_put_({torch::indexing::Slice(), 2}, s.squeeze(1));
  const torch::Tensor p = pca_2d(x);
  ASSERT_EQ(p.sizes(), (std::vector<std::int64_t>{200, 2}));
  const double var0 = p.select(1, 0).var().item<double>(),
               var1 = p.select(1, 1).var().item<double>();
  EXPECT_NEAR(var0 / t.var().item<double>(), 1.0, 0.05);
  EXPECT_NEAR(var1 / s.var().item<double>(), 1.0, 0.1);
}

}  // namespace
}  // namespace vla::train
