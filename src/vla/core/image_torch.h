// Image <-> torch::Tensor. Models take float CHW in [0, 1]; images are uint8 HWC.
#pragma once

#include <torch/torch.h>

#include "vla/core/image.h"

namespace vla {

// [C, H, W] float32 in [0, 1] (a copy; the image may go away afterwards).
torch::Tensor image_to_tensor(const Image& image);

// Accepts [C, H, W] or [H, W, C]-with-channels_last=true, float in [0, 1] (clamped) or uint8.
Image tensor_to_image(const torch::Tensor& tensor, bool channels_last = false);

}  // namespace vla
