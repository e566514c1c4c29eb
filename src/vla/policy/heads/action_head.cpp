#include "vla/policy/heads/action_head.h"

namespace vla::policy {

HeadContext HeadContext::expand(std::int64_t n) const {
  HeadContext out;
  if (prefix.defined()) out.prefix = prefix.expand({n, -1, -1});  // undefined: cache only
  out.prefix_kv = prefix_kv.expand(n);
  out.backbone = backbone;
  return out;
}

torch::Tensor HeadContext::suffix_positions(std::int64_t t, std::int64_t offset) const {
  torch::Tensor start = prefix_kv.key_valid.to(torch::kLong).sum(1, /*keepdim=*/true) + offset;
  return start + torch::arange(t, torch::kLong).unsqueeze(0);
}

}  // namespace vla::policy
