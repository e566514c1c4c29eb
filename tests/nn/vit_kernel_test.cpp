// The ViT inference kernel (vit_kernel.h) against the eager encoder it replaces: learned and
// sinusoidal positions, several batch sizes and odd shapes (one patch, head widths that are not
// a multiple of the vector width, channels ≠ 3), non-trivial norms and biases; and the cases
// that must stay eager (grad mode, an unmerged LoRA adapter).
#include "vla/nn/vit_kernel.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vla/nn/vit.h"

namespace vla::nn {
namespace {

VitConfig vit_config(std::int64_t image, std::int64_t patch, std::int64_t hidden,
                     std::int64_t heads, std::int64_t inter, const std::string& positions) {
  VitConfig c;
  c.image_size = image;
  c.patch_size = patch;
  c.hidden_size = hidden;
  c.num_heads = heads;
  c.intermediate_size = inter;
  c.num_layers = 2;
  c.positions = positions;
  return c;
}

// Every 1-D parameter (norm weights, biases) random, so a missing bias or a swapped norm shows.
void randomize_vectors(VitEncoderImpl& vit) {
  torch::NoGradGuard g;
  for (auto& p : vit.parameters())
    if (p.dim() == 1) p.uniform_(-0.5, 1.5);
}

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

TEST(VitKernel, MatchesEagerForPositionsBatchesAndOddShapes) {
  struct Case {
    VitConfig config;
    std::vector<std::int64_t> batches;
  };
  const std::vector<Case> cases = {
      {vit_config(64, 8, 96, 4, 192, "learned"), {1, 2, 5}},    // nav_demo's encoder
      {vit_config(128, 16, 96, 4, 192, "sinusoidal"), {1, 2}},  // tabletop's, two cameras
      {vit_config(24, 8, 20, 5, 37, "learned"), {3}},           // dh = 4, odd widths
      {vit_config(8, 8, 12, 3, 7, "sinusoidal"), {1, 4}},       // one patch per image
  };
  torch::manual_seed(0);
  for (const Case& k : cases) {
    VitEncoder vit(k.config);
    randomize_vectors(*vit);
    vit->eval();
    for (std::int64_t b : k.batches) {
      torch::Tensor images = torch::rand({b, 3, k.config.image_size, k.config.image_size});
      torch::NoGradGuard g;
      ASSERT_TRUE(vit_kernel_supports(*vit, images));
      torch::Tensor eager = vit->forward_eager(images);
      torch::Tensor kernel = vit->forward(images);  // dispatches to the kernel
      ASSERT_EQ(kernel.sizes(), eager.sizes());
      EXPECT_LT(max_abs_diff(kernel, eager), 2e-5)
          << k.config.image_size << "/" << k.config.patch_size << " " << k.config.positions
          << " batch " << b;
      EXPECT_LT(max_abs_diff(vit_forward_kernel(*vit, images), eager), 2e-5);
    }
  }
}

TEST(VitKernel, ReadsNonContiguousImagesAndOtherChannelCounts) {
  VitConfig c = vit_config(16, 4, 16, 2, 24, "learned");
  c.channels = 1;
  torch::manual_seed(1);
  VitEncoder vit(c);
  randomize_vectors(*vit);
  // A strided view: every other image of a larger batch.
  torch::Tensor images = torch::rand({6, 1, 16, 16}).slice(0, 0, 6, 2);
  ASSERT_FALSE(images.is_contiguous());
  torch::NoGradGuard g;
  EXPECT_LT(max_abs_diff(vit->forward(images), vit->forward_eager(images)), 2e-5);
}

TEST(VitKernel, GradModeAndUnmergedAdaptersStayEager) {
  VitConfig c = vit_config(16, 8, 16, 2, 24, "learned");
  VitEncoder vit(c);
  torch::Tensor images = torch::rand({2, 3, 16, 16});
  EXPECT_FALSE(vit_kernel_supports(*vit, images));  // grad mode on: training
  torch::Tensor out = vit->forward(images);
  EXPECT_TRUE(out.requires_grad());  // the eager graph, so backward works
  {
    torch::NoGradGuard g;
    EXPECT_TRUE(vit_kernel_supports(*vit, images));
    EXPECT_FALSE(vit_kernel_supports(*vit, images.to(torch::kDouble)));
  }
  Linear fc1 = vit->layers()[1]->mlp->fc1;  // a copy of the holder: the same module
  fc1->add_adapter({});
  {
    torch::NoGradGuard g;
    torch::nn::init::normal_(fc1->lora_B(), 0.0, 0.1);  // a live adapter changes the output
    EXPECT_FALSE(vit_kernel_supports(*vit, images));
    fc1->merge();  // folded into the weight: the kernel reads it
    EXPECT_TRUE(vit_kernel_supports(*vit, images));
    torch::Tensor merged = vit->forward(images);
    fc1->unmerge();
    EXPECT_FALSE(vit_kernel_supports(*vit, images));
    EXPECT_LT(max_abs_diff(merged, vit->forward(images)), 2e-5);  // eager with the live adapter
  }
}

}  // namespace
}  // namespace vla::nn
