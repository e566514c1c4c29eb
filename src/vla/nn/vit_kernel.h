// Inference kernel for the ViT image encoder (vit.h): the patch convolution as im2col + one
// matrix product, and every block's projections as one product over all B·N patch rows of the
// batch (M = images × patches; q/k/v fused, see AttentionImpl), on the packed-once weights of
// packed_weights.h (BLAS, blas.h, without AVX-512);
// LayerNorm, softmax and GELU-tanh as the vectorized loops of fast_math.h; attention one image
// and head at a time. It exists for the same reason as decoder_kernel.h: at the policies' widths
// (96 channels, 64 patches) eager libtorch spends its time in per-op dispatch and allocation.
//
// Contract: the same math as VitEncoderImpl::forward_eager within float rounding (tests compare
// both); used only where vit_kernel_supports() says so — grad mode off, float CPU images and
// plain float weights (biases as eager has them, no unmerged LoRA) — so training, adapters and
// other dtypes keep the eager path.
#pragma once

#include <torch/torch.h>

namespace vla::nn {

class VitEncoderImpl;

// True when vit_forward_kernel may run `vit` on `images` now (see the contract above).
bool vit_kernel_supports(const VitEncoderImpl& vit, const torch::Tensor& images);

// images [B, C, S, S] float in [0, 1] (shape already checked) -> [B, num_patches, hidden].
torch::Tensor vit_forward_kernel(const VitEncoderImpl& vit, const torch::Tensor& images);

}  // namespace vla::nn
