#include <gtest/gtest.h>

#include <string>

#include "vla/core/error.h"
#include "vla/policy/heads/registry.h"
#include "vla/policy/policy_config.h"

namespace vla::policy {
namespace {

// Code outside the heads asks these properties instead of testing a head's name.
TEST(HeadRegistry, DescribesEveryHead) {
  EXPECT_EQ(head_names(), (std::vector<std::string>{"flow", "diffusion", "token", "json"}));
  for (const std::string& name : head_names()) {
    const HeadDescription& h = describe_head(name);
    EXPECT_EQ(h.name, name);
    EXPECT_EQ(h.emits_commands, name == "json") << name;
    PolicyConfig c = PolicyConfig::preset(name);
    EXPECT_EQ(c.resolved_action_normalization(), h.default_action_normalization) << name;
    // A command head's preset is its one (distance, angle) step.
    if (h.emits_commands) EXPECT_TRUE(c.chunk_size == 1 && c.action_dim == 2) << name;
  }
  EXPECT_EQ(describe_head("token").default_action_normalization, "quantile");
  EXPECT_EQ(describe_head("diffusion").default_action_normalization, "min_max");
  EXPECT_EQ(describe_head("flow").default_action_normalization, "mean_std");
}

TEST(HeadRegistry, AnUnknownHeadIsNamedWithTheKnownOnes) {
  try {
    describe_head("jsonl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kBadConfig);
    EXPECT_NE(std::string(e.what()).find("head must be one of flow, diffusion, token, json; "
                                         "got 'jsonl'"),
              std::string::npos)
        << e.what();
  }
  PolicyConfig c;
  c.head = "jsonl";
  EXPECT_THROW(c.validate(), Error);
}

}  // namespace
}  // namespace vla::policy
