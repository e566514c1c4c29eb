// Boolean attention masks: true = the query may attend to the key. Shapes are [B, Tq, Tk].
//
// The π0 layout is expressed with block ids: token i may attend token j iff
// block[j] <= block[i] and j is a valid (non-padding) key. One shared block id for the whole
// prefix (images + text + state) makes it bidirectional; giving every suffix token its own
// increasing id makes the suffix causal; giving the action tokens one id makes them attend to
// each other bidirectionally while the prefix never sees them.
#pragma once

#include <torch/torch.h>

namespace vla::nn {

// block_ids [B, T] int64, key_valid [B, T] bool (undefined = all valid) -> [B, T, T].
torch::Tensor block_attention_mask(const torch::Tensor& block_ids,
                                   const torch::Tensor& key_valid = {});

// Causal mask for T tokens: [1, T, T].
torch::Tensor causal_mask(std::int64_t t);

// Mask for T new tokens that follow S cached ones: every new token sees every valid cached key
// (past_valid [B, S] bool); among themselves they are causal or fully bidirectional.
// Returns [B, T, S + T].
torch::Tensor suffix_mask(const torch::Tensor& past_valid, std::int64_t t, bool causal);

}  // namespace vla::nn
