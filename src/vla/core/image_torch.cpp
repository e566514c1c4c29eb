#include "vla/core/image_torch.h"

#include "vla/core/error.h"

namespace vla {

torch::Tensor image_to_tensor(const Image& image) {
  if (image.empty()) throw_invalid_argument("image_to_tensor: empty image");
  auto hwc = torch::from_blob(const_cast<std::uint8_t*>(image.pixels.data()),
                              {image.height, image.width, image.channels}, torch::kUInt8);
  return hwc.permute({2, 0, 1}).to(torch::kFloat32).div_(255.0f).contiguous();
}

Image tensor_to_image(const torch::Tensor& tensor, bool channels_last) {
  if (tensor.dim() != 3) {
    throw_invalid_argument("tensor_to_image: expected a 3-d tensor, got " +
                           std::to_string(tensor.dim()) + " dimensions");
  }
  torch::Tensor hwc = channels_last ? tensor : tensor.permute({1, 2, 0});
  if (hwc.scalar_type() != torch::kUInt8) {
    hwc = hwc.to(torch::kFloat32).mul(255.0f).round().clamp(0, 255).to(torch::kUInt8);
  }
  hwc = hwc.contiguous().cpu();
  Image image(static_cast<int>(hwc.size(1)), static_cast<int>(hwc.size(0)),
              static_cast<int>(hwc.size(2)));
  if (image.channels != 1 && image.channels != 3 && image.channels != 4) {
    throw_invalid_argument("tensor_to_image: expected 1, 3 or 4 channels, got " +
                           std::to_string(image.channels));
  }
  std::memcpy(image.pixels.data(), hwc.data_ptr<std::uint8_t>(), image.pixels.size());
  return image;
}

}  // namespace vla
