// Encoders, projector, FiLM: shapes, names, and the properties each promises.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vla/core/error.h"
#include "vla/nn/film.h"
#include "vla/nn/projector.h"
#include "vla/nn/resnet.h"
#include "vla/nn/vit.h"

namespace vla::nn {
namespace {

TEST(Vit, ShapesNamesAndPositions) {
  VitConfig c;
  c.image_size = 32;
  c.patch_size = 8;
  c.hidden_size = 32;
  c.num_layers = 1;
  c.num_heads = 2;
  c.intermediate_size = 64;
  VitEncoder vit(c);
  torch::Tensor out = vit->forward(torch::rand({2, 3, 32, 32}));
  EXPECT_EQ(out.sizes(), (torch::IntArrayRef{2, 16, 32}));
  auto params = vit->named_parameters();
  EXPECT_NE(params.find("embeddings.patch_embedding.weight"), nullptr);
  EXPECT_NE(params.find("embeddings.position_embedding"), nullptr);
  EXPECT_NE(params.find("encoder.layers.0.self_attn.q_proj.bias"), nullptr);
  EXPECT_NE(params.find("encoder.layers.0.mlp.fc2.weight"), nullptr);
  c.positions = "sinusoidal";
  VitEncoder fixed(c);
  EXPECT_EQ(fixed->named_parameters().find("embeddings.position_embedding"), nullptr);
  EXPECT_NE(fixed->named_buffers().find("embeddings.position_embedding"), nullptr);
  EXPECT_THROW(vit->forward(torch::rand({1, 3, 16, 16})), vla::Error);
  // Patch order matters to a ViT: the sinusoidal table gives every patch a distinct position.
  torch::Tensor pe = sinusoidal_positions_2d(4, 32);
  EXPECT_GT((pe[1] - pe[4]).abs().max().item<double>(), 0.1);
}

TEST(ResNet, TokensPerCell) {
  ResNetConfig c;
  c.image_size = 32;
  c.widths = {16, 32};
  c.groups = 4;
  ResNetEncoder net(c);
  torch::Tensor out = net->forward(torch::rand({3, 3, 32, 32}));
  EXPECT_EQ(out.sizes(), (torch::IntArrayRef{3, c.grid() * c.grid(), 32}));
  EXPECT_EQ(c.grid(), 4);
}

TEST(ResNet, SpatialSoftmaxKeypointsGiveTheAttendedCellAndItsPosition) {
  // 2 channels on a 4 × 4 grid (rows = y, columns = x); keypoint 0 peaks at row 1, column 3,
  // keypoint 1 is uniform.
  torch::Tensor features = torch::randn({1, 2, 4, 4});
  torch::Tensor logits = torch::zeros({1, 2, 4, 4});
  logits[0][0][1][3] = 60.0;
  torch::Tensor out = spatial_softmax_keypoints(features, logits);
  ASSERT_EQ(out.sizes(), (torch::IntArrayRef{1, 2, 4}));
  EXPECT_NEAR(out[0][0][2].item<double>(), 0.75, 1e-5);   // x of column 3: (3.5 / 4)·2 − 1
  EXPECT_NEAR(out[0][0][3].item<double>(), -0.25, 1e-5);  // y of row 1
  EXPECT_NEAR(out[0][0][0].item<double>(), features[0][0][1][3].item<double>(), 1e-5);
  EXPECT_NEAR(out[0][1][2].item<double>(), 0.0, 1e-6);  // uniform: the centre
  EXPECT_NEAR(out[0][1][1].item<double>(), features[0][1].mean().item<double>(), 1e-5);
}

TEST(ResNet, KeypointTokensFollowABrightSquare) {
  torch::manual_seed(0);
  ResNetConfig c;
  c.image_size = 32;
  c.widths = {16, 32};
  c.groups = 4;
  c.keypoints = 6;
  ResNetEncoder net(c);
  EXPECT_EQ(net->output_dim(), 34);
  torch::Tensor left = torch::zeros({1, 3, 32, 32}), right = torch::zeros({1, 3, 32, 32});
  left.index_put_(
      {0, torch::indexing::Slice(), torch::indexing::Slice(12, 20), torch::indexing::Slice(2, 10)},
      1.0);
  right.index_put_(
      {0, torch::indexing::Slice(), torch::indexing::Slice(12, 20), torch::indexing::Slice(22, 30)},
      1.0);
  torch::Tensor out = net->forward(torch::cat({left, right}));
  ASSERT_EQ(out.sizes(), (torch::IntArrayRef{2, 6, 34}));
  EXPECT_LE(out.slice(2, 32).abs().max().item<double>(), 1.0);
  // The image is all that differs, so the coordinates must move with the square.
  EXPECT_GT((out[0].slice(1, 32) - out[1].slice(1, 32)).abs().max().item<double>(), 1e-3);
  c.keypoints = -1;
  EXPECT_THROW(ResNetEncoder{c}, vla::Error);
}

TEST(Projector, LinearGeluLinear) {
  torch::manual_seed(0);
  Projector p(6, 10, 8);
  torch::Tensor x = torch::randn({2, 3, 6});
  torch::Tensor expect = p->linear_2->forward(torch::gelu(p->linear_1->forward(x)));
  EXPECT_TRUE(torch::allclose(p->forward(x), expect));
  EXPECT_EQ(p->forward(x).size(-1), 10);
}

TEST(Film, StartsAsIdentityThenModulates) {
  Film f(4, 6);
  torch::Tensor x = torch::randn({2, 5, 6}), c = torch::randn({2, 4});
  EXPECT_TRUE(torch::equal(f->forward(x, c), x));
  {
    torch::NoGradGuard g;
    f->proj->bias.fill_(0.5);  // γ = β = 0.5
  }
  EXPECT_LE((f->forward(x, c) - (x * 1.5 + 0.5)).abs().max().item<double>(), 1e-6);
}

}  // namespace
}  // namespace vla::nn
