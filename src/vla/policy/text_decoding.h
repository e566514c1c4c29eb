// Text after the prefix, written by the backbone's own LM head: the shared core of the JSON
// command head (grammar-constrained) and of caption / question-answering training (seed 001
// stage 1, seed 002 co-training), where the answer is free text ended by a newline token.
//
// Layout: [prefix (bidirectional)] [begin] t_1 … t_n, causal over the suffix; position i of the
// suffix predicts t_{i+1}. `begin` is a learned [W] vector standing in for a start token.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "vla/policy/heads/action_head.h"
#include "vla/text/tokenizer.h"

namespace vla::policy {

// Teacher-forced next-token cross-entropy of `targets` [B, T] int64 (padding −1) after the
// prefix. Differentiable through the prefix's keys/values and `begin`.
torch::Tensor teacher_forced_loss(const HeadContext& context, const torch::Tensor& begin,
                                  const torch::Tensor& targets);
// The same cross-entropy per target token, [B, T] float, 0 at padding (so its sum over the
// non-padding count is teacher_forced_loss): for weighted losses and per-token diagnosis.
torch::Tensor teacher_forced_token_losses(const HeadContext& context, const torch::Tensor& begin,
                                          const torch::Tensor& targets);

// Tokenizes texts for teacher forcing → [B, T] int64 padded −1. With `terminator` >= 0 it is
// appended to every row (free text needs an end; the JSON grammar does not).
torch::Tensor encode_text_targets(const text::Tokenizer& tokenizer,
                                  const std::vector<std::string>& texts,
                                  text::TokenId terminator = -1);

// The id that ends a free-text answer: the tokenizer's encoding of "\n" (a byte-level BPE
// always has it). Throws if the tokenizer encodes "\n" as more than one token.
text::TokenId newline_token(const text::Tokenizer& tokenizer);

// Greedy decoding from a batch-1 context until `terminator` or `max_tokens`; returns the text
// without the terminator.
std::string greedy_text(const HeadContext& context, const torch::Tensor& begin,
                        const text::Tokenizer& tokenizer, text::TokenId terminator,
                        std::int64_t max_tokens);

}  // namespace vla::policy
