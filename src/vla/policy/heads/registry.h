// The explicit list of built-in action heads (no static registration: the linker would drop it
// from a static library). Adding a head: its description line and its factory branch here
// (docs/models.md, "Adding a head").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vla/policy/heads/action_head.h"
#include "vla/policy/policy_config.h"
#include "vla/text/tokenizer.h"

namespace vla::policy {

// What code outside the heads asks of a head instead of testing its name, so that adding a head
// touches this list and its factory only.
struct HeadDescription {
  std::string name;
  // Seed-001 text commands (vla/core/json_command.h), one per step, read back as a (distance m,
  // signed angle rad) row, instead of continuous action chunks: the head needs a tokenizer,
  // chunk_size 1 and action_dim 2, trains on command texts and drives the JSON interface.
  bool emits_commands = false;
  std::string default_action_normalization;  // what policy.action_normalization "" means
};

// The built-in heads, in the order `vla` lists them.
const std::vector<HeadDescription>& head_descriptions();
std::vector<std::string> head_names();
// Throws kBadConfig naming the known heads for an unknown name.
const HeadDescription& describe_head(const std::string& name);
// Throws kBadConfig listing the known names for an unknown config.head.
std::shared_ptr<ActionHead> make_head(const PolicyConfig& config,
                                      std::shared_ptr<const text::Tokenizer> tokenizer);

}  // namespace vla::policy
