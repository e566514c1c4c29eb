// JSON command head: grammar-constrained decoding always yields valid commands; majority vote.
#include "vla/policy/heads/json_head.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cctype>
#include <map>
#include <set>

#include "test_util.h"
#include "vla/core/error.h"
#include "vla/policy/text_decoding.h"
#include "vla/text/hf_tokenizer.h"

namespace vla::policy {
namespace {

std::shared_ptr<const text::Tokenizer> tokenizer() {
  static std::shared_ptr<const text::Tokenizer> tok =
      text::HfTokenizer::from_json(testing::command_tokenizer_json());
  return tok;
}

TEST(CommandGrammar, AcceptsExactlyTheCanonicalCommands) {
  CommandGrammar g;
  EXPECT_TRUE(g.accepts(R"({"action": "move", "params": {"distance": 1.5}})"));
  EXPECT_TRUE(g.accepts(R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})"));
  EXPECT_TRUE(
      g.accepts(R"({"action": "rotate", "params": {"angle": 0.25, "is_clockwise": true}})"));
  EXPECT_FALSE(g.accepts(R"({"action": "move", "params": {"distance": 01}})"));
  EXPECT_FALSE(g.accepts(R"({"action": "move", "params": {"distance": 1.}})"));
  EXPECT_FALSE(g.accepts(R"({"action": "jump", "params": {"distance": 1}})"));
  EXPECT_FALSE(g.accepts(R"({"action": "move", "params": {"distance": 1.5})"));
  EXPECT_FALSE(g.accepts(R"({"action": "rotate", "params": {"angle": 10}})"));
}

TEST(JsonCommand, ParseVoteAndSignature) {
  auto m = parse_json_command(R"({"action": "move", "params": {"distance": 1.5}})").command;
  ASSERT_TRUE(m);
  EXPECT_EQ(m->signature(), (std::pair<double, double>{1.5, 0.0}));
  auto r =
      parse_json_command(R"({"action": "rotate", "params": {"angle": 90, "is_clockwise": true}})")
          .command;
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->signature().second, -M_PI / 2, 1e-12);
  EXPECT_FALSE(parse_json_command(R"({"action": "move", "params": {"distance": "far"}})").command);
  EXPECT_FALSE(parse_json_command(R"({"action": "move"})").command);
  EXPECT_FALSE(parse_json_command("not json").command);
  EXPECT_EQ(parse_json_command(m->to_json_text()).command, m);
  // 3 × rotate-left 10°, 2 × move 1.5, 1 invalid: the rotation wins; its first index is 1.
  auto rot =
      parse_json_command(R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})")
          .command;
  std::vector<std::optional<JsonCommand>> votes = {m, rot, std::nullopt, m, rot, rot};
  EXPECT_EQ(majority_vote(votes), std::optional<std::size_t>(1));
  // A tie goes to the signature seen first.
  EXPECT_EQ(majority_vote({rot, m, m, rot}), std::optional<std::size_t>(0));
  EXPECT_EQ(majority_vote({std::nullopt}), std::nullopt);
}

TEST(JsonHead, MedianDistanceVoteTakesTheMedianMoveOfTheWinningAction) {
  auto move = [](double d) {
    return parse_json_command(R"({"action": "move", "params": {"distance": )" + std::to_string(d) +
                              "}}")
        .command;
  };
  auto left =
      parse_json_command(R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})")
          .command;
  // Four moves (all different: under the seed's vote the first, 2.5, wins), two rotations, one
  // invalid: a move wins, and its distance is the lower middle one, 1.2 at index 5.
  const std::vector<std::optional<JsonCommand>> samples = {move(2.5),    left,      move(0.9), left,
                                                           std::nullopt, move(1.2), move(1.6)};
  EXPECT_EQ(majority_vote(samples), std::optional<std::size_t>(1));  // a rotation: 2 of a kind
  EXPECT_EQ(median_distance_vote(samples), std::optional<std::size_t>(5));
  // Odd count: the middle one. A stop ("move 0.0") is its own choice, not a short move.
  EXPECT_EQ(median_distance_vote({move(3.0), move(1.0), move(2.0)}), std::optional<std::size_t>(2));
  EXPECT_EQ(median_distance_vote({move(0.0), move(0.0), move(1.0)}), std::optional<std::size_t>(0));
  // A rotation that wins is returned as the first of its kind, as in the seed's vote.
  EXPECT_EQ(median_distance_vote({move(1.0), left, left}), std::optional<std::size_t>(1));
  EXPECT_EQ(median_distance_vote({std::nullopt}), std::nullopt);
  // The config names the vote; anything else is refused.
  JsonHeadConfig c;
  c.vote = "mean";
  try {
    c.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("policy.json.vote"), std::string::npos) << e.what();
  }
}

TEST(JsonHead, TenThousandUntrainedSamplesAtTemperature1p5AreAllValid) {
  torch::manual_seed(20);
  nn::LlamaForCausalLM lm(
      testing::tiny_backbone(static_cast<std::int64_t>(tokenizer()->vocab_size())));
  {
    // An untrained model with sharp random logits: the mask, not the model, keeps them valid.
    torch::NoGradGuard g;
    lm->model->embed_tokens->weight.normal_(0, 1.0);
  }
  JsonCommandHead head(JsonHeadConfig{}, lm->config(), tokenizer());
  HeadContext ctx = testing::fixed_context(lm);
  torch::NoGradGuard g;
  auto gen = at::detail::createCPUGenerator(5);
  int valid = 0, moves = 0;
  std::set<std::string> distinct;
  for (int round = 0; round < 5; ++round) {
    for (const auto& text : head.generate(ctx, 2000, 1.5, gen)) {
      auto cmd = parse_json_command(text).command;
      if (cmd) ++valid;
      ASSERT_TRUE(cmd) << text;
      moves += cmd->kind == JsonCommand::Kind::kMove;
      distinct.insert(text);
    }
  }
  EXPECT_EQ(valid, 10000);
  EXPECT_GT(moves, 0);
  EXPECT_LT(moves, 10000);          // both actions occur: the mask does not force one branch
  EXPECT_GT(distinct.size(), 20u);  // and the samples are genuinely random
}

TEST(JsonHead, LearnsACommandAndMajorityVotePicksTheMostFrequent) {
  torch::manual_seed(21);
  nn::LlamaForCausalLM lm(
      testing::tiny_backbone(static_cast<std::int64_t>(tokenizer()->vocab_size())));
  JsonHeadConfig cfg;
  cfg.samples = 10;
  cfg.temperature = 1.0;
  JsonCommandHead head(cfg, lm->config(), tokenizer());
  HeadContext ctx = testing::fixed_context(lm);
  // 70 % of the training targets say rotate left 10°, 30 % move 1.5 m.
  const std::string rot = R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": false}})";
  const std::string mov = R"({"action": "move", "params": {"distance": 1.5}})";
  std::vector<std::string> targets;
  for (int i = 0; i < 10; ++i) targets.push_back(i < 7 ? rot : mov);
  torch::Tensor ids = head.encode_targets(targets);
  HeadContext batch = ctx.expand(10);
  testing::train({&head, lm.get()}, 200, 3e-3, [&](int) { return head.loss(batch, ids); });
  head.eval();
  torch::NoGradGuard g;
  EXPECT_EQ(head.generate(ctx, 1, 0.0, {})[0], rot);  // greedy picks the majority text
  // decide() draws k samples and returns the most frequent signature: replay the same draws.
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    auto g1 = at::detail::createCPUGenerator(seed);
    auto texts = head.generate(ctx, 10, 1.0, g1);
    std::map<std::pair<double, double>, int> counts;
    for (const auto& t : texts) ++counts[parse_json_command(t).command->signature()];
    int top = 0;
    for (const auto& [sig, n] : counts) top = std::max(top, n);
    auto g2 = at::detail::createCPUGenerator(seed);
    auto [cmd, text] = head.decide(ctx, g2);
    EXPECT_EQ(counts[cmd.signature()], top) << "seed " << seed << " chose " << text;
  }
}

TEST(JsonHead, DecisionMaskMarksTheTokensThatCarryTheChoice) {
  nn::LlamaForCausalLM lm(
      testing::tiny_backbone(static_cast<std::int64_t>(tokenizer()->vocab_size())));
  JsonCommandHead head(JsonHeadConfig{}, lm->config(), tokenizer());
  const std::vector<std::string> cmds = {
      R"({"action": "move", "params": {"distance": 1.25}})",
      R"({"action": "rotate", "params": {"angle": 30, "is_clockwise": false}})"};
  torch::Tensor ids = head.encode_targets(cmds);
  torch::Tensor mask = head.decision_mask(ids);
  ASSERT_EQ(mask.sizes(), ids.sizes());
  for (std::int64_t i = 0; i < ids.size(0); ++i) {
    std::string marked, unmarked;
    for (std::int64_t j = 0; j < ids.size(1); ++j) {
      const std::int64_t id = ids[i][j].item<std::int64_t>();
      if (id < 0) {
        EXPECT_FALSE(mask[i][j].item<bool>());  // padding never counts
        continue;
      }
      (mask[i][j].item<bool>() ? marked : unmarked) +=
          tokenizer()->decode({static_cast<text::TokenId>(id)});
    }
    // Every digit and the action's first letter sit in marked tokens; the template does not.
    for (char c : unmarked) EXPECT_FALSE(std::isdigit(static_cast<unsigned char>(c))) << unmarked;
    EXPECT_LT(marked.size(), cmds[static_cast<std::size_t>(i)].size() / 2) << marked;
    EXPECT_NE(marked.find(i == 0 ? "1" : "3"), std::string::npos) << marked;
    EXPECT_NE(marked.find(i == 0 ? "m" : "r"), std::string::npos) << marked;
    if (i == 1) {
      EXPECT_NE(marked.find('f'), std::string::npos) << marked;  // false
    }
  }
  EXPECT_THROW(head.decision_mask(torch::zeros({2}, torch::kLong)), Error);
}

TEST(JsonHead, DecisionWeightReweightsOnlyTheDecisionTokens) {
  torch::manual_seed(22);
  nn::LlamaForCausalLM lm(
      testing::tiny_backbone(static_cast<std::int64_t>(tokenizer()->vocab_size())));
  JsonHeadConfig cfg;
  JsonCommandHead plain(cfg, lm->config(), tokenizer());
  cfg.decision_weight = 4.0;
  JsonCommandHead weighted(cfg, lm->config(), tokenizer());
  {
    torch::NoGradGuard g;
    weighted.named_parameters()["begin"].copy_(plain.named_parameters()["begin"]);
  }
  HeadContext ctx = testing::fixed_context(lm).expand(2);
  torch::Tensor ids = plain.encode_targets(
      {R"({"action": "move", "params": {"distance": 0.5}})",
       R"({"action": "rotate", "params": {"angle": 10, "is_clockwise": true}})"});
  torch::NoGradGuard g;
  const torch::Tensor begin = plain.named_parameters()["begin"];
  torch::Tensor per = teacher_forced_token_losses(ctx, begin, ids);
  torch::Tensor valid = (ids >= 0).to(torch::kFloat);
  // Weight 1 is exactly the plain mean; per-token losses sum to it over the real tokens.
  EXPECT_NEAR(plain.loss(ctx, ids).item<double>(),
              teacher_forced_loss(ctx, begin, ids).item<double>(), 1e-6);
  EXPECT_NEAR((per.sum() / valid.sum()).item<double>(), plain.loss(ctx, ids).item<double>(), 1e-5);
  EXPECT_EQ((per * (1 - valid)).abs().sum().item<double>(), 0.0);
  torch::Tensor w = torch::where(plain.decision_mask(ids), valid * 4.0, valid);
  const double expected = ((per * w).sum() / w.sum()).item<double>();
  EXPECT_NEAR(weighted.loss(ctx, ids).item<double>(), expected, 1e-5);
  EXPECT_GT(std::abs(expected - plain.loss(ctx, ids).item<double>()), 1e-4);
  cfg.decision_weight = 0.0;
  EXPECT_THROW(cfg.validate(), Error);
}

}  // namespace
}  // namespace vla::policy
