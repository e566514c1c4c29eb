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
