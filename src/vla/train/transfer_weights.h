// Transfer of part of another checkpoint's weights into a fresh policy (recipe key `transfer`):
// e.g. the vision encoder a nav_flow run learned, handed to a nav_json run whose stages then
// train the rest. Unlike `init` (the whole checkpoint: weights, tokenizer, normalizers, and the
// same architecture), only the selected tensors are copied, so the two policies may differ
// everywhere else (head, tokenizer, vocabulary).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace vla::policy {
class Policy;
}

namespace vla::train {

struct TransferConfig {
  std::string from;                  // checkpoint directory; empty = no transfer
  std::vector<std::string> modules;  // name patterns (param_patterns.h), e.g. [vision]
  template <class V>
  void visit(V& v) {
    v("from", from);
    v("modules", modules);
  }
};

// Copies every tensor of `policy` (parameters and buffers) whose name `config.modules` selects
// from the checkpoint's model.safetensors, in place. Returns how many were copied. Throws
// vla::Error (kBadConfig) naming what is wrong: not a checkpoint directory, a pattern that
// selects nothing (`transfer.modules[i]`), a selected tensor the checkpoint lacks or holds with
// another shape, a token embedding (`embed_tokens`, `lm_head`) copied into a policy whose
// tokenizer numbers the tokens otherwise than the checkpoint's tokenizer.json.
std::size_t transfer_weights(policy::Policy& policy, const TransferConfig& config);

}  // namespace vla::train
