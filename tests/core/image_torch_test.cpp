#include "vla/core/image_torch.h"

#include <gtest/gtest.h>

#include "vla/core/error.h"

namespace {

TEST(ImageTorch, RoundTripThroughFloatTensor) {
  vla::Image image(6, 4, 3);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = static_cast<std::uint8_t>(i * 3);
  const auto tensor = vla::image_to_tensor(image);
  ASSERT_EQ(tensor.sizes(), torch::IntArrayRef({3, 4, 6}));
  EXPECT_NEAR(tensor[1][0][0].item<float>(), image.at(0, 0, 1) / 255.0f, 1e-6);
  EXPECT_NEAR(tensor[2][3][5].item<float>(), image.at(5, 3, 2) / 255.0f, 1e-6);
  EXPECT_EQ(vla::tensor_to_image(tensor), image);
  EXPECT_THROW(vla::tensor_to_image(torch::zeros({2, 2})), vla::Error);
}

}  // namespace
