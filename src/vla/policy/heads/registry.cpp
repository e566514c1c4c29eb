#include "vla/policy/heads/registry.h"

#include "vla/core/error.h"

namespace vla::policy {

const std::vector<HeadDescription>& head_descriptions() {
  static const std::vector<HeadDescription> heads = {
      {"flow", false, "mean_std"},
      {"diffusion", false, "min_max"},  // [-1, 1], matching the clipped x_0 estimate
      {"token", false, "quantile"},     // OpenVLA's 1st/99th percentile bounds
      {"json", true, "mean_std"},
  };
  return heads;
}

std::vector<std::string> head_names() {
  std::vector<std::string> names;
  for (const HeadDescription& h : head_descriptions()) names.push_back(h.name);
  return names;
}

const HeadDescription& describe_head(const std::string& name) {
  for (const HeadDescription& h : head_descriptions()) {
    if (h.name == name) return h;
  }
  std::string known;
  for (const auto& n : head_names()) known += (known.empty() ? "" : ", ") + n;
  throw_bad_config("head must be one of " + known + "; got '" + name + "'");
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
