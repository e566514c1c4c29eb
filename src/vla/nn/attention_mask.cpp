#include "vla/nn/attention_mask.h"

#include "vla/core/error.h"

namespace vla::nn {

torch::Tensor block_attention_mask(const torch::Tensor& block_ids, const torch::Tensor& key_valid) {
  if (block_ids.dim() != 2)
    throw_invalid_argument("block_attention_mask: block_ids must be [B, T]");
  torch::Tensor mask = block_ids.unsqueeze(1) <= block_ids.unsqueeze(2);  // [B, Tq, Tk]
  if (key_valid.defined()) mask = mask.logical_and(key_valid.to(torch::kBool).unsqueeze(1));
  return mask;
}

torch::Tensor causal_mask(std::int64_t t) {
  return torch::ones({t, t}, torch::kBool).tril().unsqueeze(0);
}

torch::Tensor suffix_mask(const torch::Tensor& past_valid, std::int64_t t, bool causal) {
  const std::int64_t b = past_valid.size(0);
  torch::Tensor past = past_valid.to(torch::kBool).unsqueeze(1).expand({b, t, past_valid.size(1)});
  torch::Tensor self =
      causal ? causal_mask(t).expand({b, t, t}) : torch::ones({b, t, t}, torch::kBool);
  return torch::cat({past, self}, 2);
}

}  // namespace vla::nn
