#include "vla/policy/heads/registry.h"

#include "vla/core/error.h"

namespace vla::policy {

std::vector<std::string> head_names() {
  return {"flow", "diffusion", "token", "json"};
}

std::shared_ptr<ActionHead> make_head(const PolicyConfig& c,
                                      std::shared_ptr<const text::Tokenizer> tokenizer) {
  if (c.head == "flow") {
    return std::make_shared<FlowMatchingHead>(c.flow, c.expert, c.backbone, c.chunk_size,
                                              c.action_dim);
  }
  if (c.head == "diffusion") {
    return std::make_shared<DiffusionHead>(c.diffusion, c.expert, c.backbone, c.chunk_size,
                                           c.action_dim);
  }
  if (c.head == "token")
    return std::make_shared<TokenHead>(c.token, c.backbone, c.chunk_size, c.action_dim);
  if (c.head == "json")
    return std::make_shared<JsonCommandHead>(c.json, c.backbone, std::move(tokenizer));
  std::string known;
  for (const auto& n : head_names()) known += (known.empty() ? "" : ", ") + n;
  throw_bad_config("unknown head '" + c.head + "'; known heads: " + known);
}

}  // namespace vla::policy
