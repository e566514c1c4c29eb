// The explicit list of built-in action heads (no static registration: the linker would drop it
// from a static library). Adding a head: one line here (docs/models.md, "Adding a head").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vla/policy/heads/action_head.h"
#include "vla/policy/policy_config.h"
#include "vla/text/tokenizer.h"

namespace vla::policy {

std::vector<std::string> head_names();
// Throws kBadConfig listing the known names for an unknown config.head.
std::shared_ptr<ActionHead> make_head(const PolicyConfig& config,
                                      std::shared_ptr<const text::Tokenizer> tokenizer);

}  // namespace vla::policy
