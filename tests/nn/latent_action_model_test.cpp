// LatentActionModel: shapes and size, the straight-through path into the encoder, learning
// four motions of a square as distinct codes, and a safetensors round trip (latent_action_model.h).
#include "vla/nn/latent_action_model.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>

#include "tests/support/temp_dir.h"
#include "vla/core/error.h"
#include "vla/core/rng_torch.h"
#include "vla/core/safetensors_torch.h"

namespace vla::nn {
namespace {

struct LamPairs {
  torch::Tensor current, future;  // [N, 3, S, S] in {0, 1}
  torch::Tensor motion;           // [N] int64: 0 up, 1 down, 2 left, 3 right
};

// A bright square of side `side` on a dark background, moved by `shift` pixels in the future frame.
LamPairs lam_square_pairs(std::int64_t n, std::int64_t size, std::uint64_t seed) {
  using torch::indexing::Slice;
  const std::int64_t side = 8, shift = 4;
  at::Generator gen = make_torch_generator(seed);
  LamPairs p{torch::zeros({n, 3, size, size}), torch::zeros({n, 3, size, size}),
             torch::randint(4, {n}, gen, torch::kLong)};
  torch::Tensor corner = torch::randint(shift, size - side - shift + 1, {n, 2}, gen, torch::kLong);
  const std::int64_t dy[4] = {-1, 1, 0, 0}, dx[4] = {0, 0, -1, 1};
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t y = corner[i][0].item<std::int64_t>(), x = corner[i][1].item<std::int64_t>();
    const std::int64_t m = p.motion[i].item<std::int64_t>();
    const std::int64_t y2 = y + dy[m] * shift, x2 = x + dx[m] * shift;
    p.current.index_put_({i, Slice(), Slice(y, y + side), Slice(x, x + side)}, 1.0);
    p.future.index_put_({i, Slice(), Slice(y2, y2 + side), Slice(x2, x2 + side)}, 1.0);
  }
  return p;
}

LatentActionConfig lam_tiny_config() {
  LatentActionConfig c;
  c.image_size = 32;
  c.channels = {8, 16};
  c.codebook.num_codes = 8;
  c.codebook.code_dim = 8;
  c.codebook.ema_decay = 0.9;
  c.codebook.dead_after = 10;
  c.codebook.seed = 3;
  return c;
}

// One core, so the numbers below do not depend on the machine's thread count.
struct LamOneThread {
  int outer = torch::get_num_threads();
  LamOneThread() { torch::set_num_threads(1); }
  ~LamOneThread() { torch::set_num_threads(outer); }
};

TEST(LatentActionModel, ShapesSizeAndTheStraightThroughPath) {
  torch::manual_seed(0);
  LatentActionModel lam;  // the defaults: 64 × 64 RGB
  std::int64_t params = 0;
  for (const auto& p : lam->parameters()) params += p.numel();
  EXPECT_EQ(params, 170'771);  // latent_action_model.h and docs/lam.md quote it
  torch::Tensor current = torch::rand({2, 3, 64, 64}), future = torch::rand({2, 3, 64, 64});
  LatentActionOutput out = lam->forward(current, future);
  EXPECT_EQ(out.reconstruction.sizes(), current.sizes());
  EXPECT_EQ(out.indices.sizes(), (torch::IntArrayRef{2, 1}));
  EXPECT_NEAR(out.loss.item<double>(),
              (out.reconstruction_loss + out.codebook_loss + out.commitment_loss).item<double>(),
              1e-6);
  // The reconstruction loss alone reaches the encoder, through the quantiser.
  out.reconstruction_loss.backward();
  torch::Tensor g = lam->named_parameters()["to_latent.weight"].grad();
  ASSERT_TRUE(g.defined());
  EXPECT_GT(g.abs().sum().item<double>(), 0.0);
  EXPECT_THROW(lam->forward(torch::rand({2, 3, 32, 32}), torch::rand({2, 3, 32, 32})), vla::Error);
  LatentActionConfig bad;
  bad.image_size = 60;  // not a multiple of 2^3
  EXPECT_THROW(LatentActionModel{bad}, vla::Error);
  // Tokens in, prediction out: the same as forward's reconstruction in eval mode.
  lam->eval();
  LatentActionOutput e = lam->forward(current, future);
  EXPECT_TRUE(torch::allclose(lam->predict(current, e.indices), e.reconstruction, 1e-5, 1e-6));
  EXPECT_TRUE(torch::equal(lam->encode_indices(current, future), e.indices));
  EXPECT_THROW(lam->decode(current, torch::zeros({2, 5})), vla::Error);
  EXPECT_THROW(lam->predict(current, torch::full({2, 1}, 16, torch::kLong)), vla::Error);
}

TEST(LatentActionModel, LearnsFourMotionsAsDistinctCodes) {
  LamOneThread one_thread;
  torch::manual_seed(3);
  LatentActionModel lam(lam_tiny_config());
  torch::optim::Adam adam(lam->parameters(), torch::optim::AdamOptions(2e-3));
  // 1,200 steps, not the 600 that suffice for this seed on this machine: two of seven seeds
  // (docs/lam.md) were still on the copy-the-frame plateau at 600 and had separated all four
  // motions by 1,200, and another CPU's rounding may send this seed down either path.
  const int steps = 1200;
  double first = 0.0, last = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < steps; ++step) {
    LamPairs batch = lam_square_pairs(32, 32, 300'000 + step);
    LatentActionOutput out = lam->forward(batch.current, batch.future);
    adam.zero_grad();
    out.loss.backward();
    adam.step();
    const double rec = out.reconstruction_loss.item<double>();
    if (step < 10) first += rec / 10.0;
    if (step >= steps - 10) last += rec / 10.0;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Held-out pairs: the code histogram per motion.
  lam->eval();
  LamPairs test = lam_square_pairs(256, 32, 7);
  torch::Tensor codes = lam->encode_indices(test.current, test.future).reshape(-1);
  torch::Tensor table = torch::zeros({4, 8}, torch::kLong);  // [motion, code]
  for (std::int64_t i = 0; i < 256; ++i) {
    table[test.motion[i].item<std::int64_t>()][codes[i].item<std::int64_t>()] += 1;
  }
  // Purity: the share of pairs whose code's majority motion is their own.
  const double purity = std::get<0>(table.max(0)).sum().item<double>() / 256.0;
  torch::Tensor majority = std::get<1>(table.max(1));  // the most used code of each motion
  const std::int64_t distinct = std::get<0>(at::_unique(majority)).numel();
  const double unchanged = torch::mse_loss(test.current, test.future).item<double>();
  std::printf(
      "LAM: reconstruction %.4f -> %.4f (x%.1f; copying the frame gives %.4f), purity "
      "%.3f, %ld distinct majority codes, %d steps in %.1f s\n",
      first, last, first / last, unchanged, purity, static_cast<long>(distinct), steps, seconds);
  // Measured here (seed 3): 0.0672 -> 0.0068 (x9.9), purity 1.0, 4 distinct codes. A model that
  // ignores its code plateaus near 0.040 (the blur of the four futures); copying scores 0.0625.
  EXPECT_GT(first / last, 3.0);
  EXPECT_LT(last, 0.5 * unchanged);
  EXPECT_GT(purity, 0.85);
  EXPECT_GE(distinct, 3);
}

TEST(LatentActionModel, SafetensorsRoundTripGivesTheSameTokens) {
  torch::manual_seed(4);
  LatentActionModel lam(lam_tiny_config());
  torch::optim::Adam adam(lam->parameters(), torch::optim::AdamOptions(2e-3));
  for (int step = 0; step < 15; ++step) {  // moves the EMA codebook and restarts dead codes
    LamPairs batch = lam_square_pairs(16, 32, 500 + step);
    LatentActionOutput out = lam->forward(batch.current, batch.future);
    adam.zero_grad();
    out.loss.backward();
    adam.step();
  }
  safetensors::NamedTensors tensors;
  for (const auto& p : lam->named_parameters()) tensors.emplace_back(p.key(), p.value());
  for (const auto& b : lam->named_buffers()) tensors.emplace_back(b.key(), b.value());
  const auto path = vla::testing::fresh_dir("lam_round_trip") / "lam.safetensors";
  safetensors::save(path, tensors);

  torch::manual_seed(99);
  LatentActionConfig other = lam_tiny_config();
  other.codebook.seed = 11;
  LatentActionModel loaded(other);
  auto stored = safetensors::load(path);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : loaded->named_parameters()) p.value().copy_(stored.at(p.key()));
    for (auto& b : loaded->named_buffers()) b.value().copy_(stored.at(b.key()));
  }
  EXPECT_EQ(stored.size(), tensors.size());
  lam->eval();
  loaded->eval();
  LamPairs test = lam_square_pairs(64, 32, 8);
  torch::Tensor a = lam->encode_indices(test.current, test.future);
  EXPECT_TRUE(torch::equal(a, loaded->encode_indices(test.current, test.future)));
  EXPECT_TRUE(torch::equal(lam->predict(test.current, a), loaded->predict(test.current, a)));
  EXPECT_TRUE(torch::equal(lam->codebook->codes(), loaded->codebook->codes()));
}

}  // namespace
}  // namespace vla::nn
