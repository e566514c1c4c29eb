// InstructVLA's stage-1 pieces (seed 002): motion descriptions written from a chunk's
// end-effector deltas, the `motion` data kind that feeds them to the language loss, and latent
// action queries, through which alone the action expert then reads the prefix.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <map>
#include <set>

#include "fixtures.h"
#include "vla/core/safetensors_torch.h"
#include "vla/data/motion_description.h"
#include "vla/policy/policy.h"
#include "vla/train/annotation_source.h"
#include "vla/train/checkpoint.h"
#include "vla/train/example_source.h"
#include "vla/train/trainer.h"

namespace vla::train {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::tiny_config;
using vla::testing::fresh_dir;

// What the tiny tabletop episodes give: chunks of 4 joint-position actions of 7 values.
SampleSpec arm_spec() {
  SampleSpec spec;
  spec.chunk_size = 4;
  spec.action_dim = 7;
  return spec;
}

// rows [dx, dy, dz, 0, 0, drz, s].
std::vector<double> ee(double dx, double dy, double dz, double s, double drz = 0) {
  return {dx, dy, dz, 0, 0, drz, s};
}

TEST(MotionDescription, NamesTheAxesThatMovedLargestFirstAndTheGripperEvent) {
  // 4 steps left (+y) 2 cm each and down 1 cm each, the gripper closing on the last.
  std::vector<std::vector<double>> rows = {ee(0, .02, -.01, 1), ee(0, .02, -.01, 1),
                                           ee(0, .02, -.01, 1), ee(0, .02, -.01, 0)};
  EXPECT_EQ(data::describe_motion(rows, 0, 4), "move the gripper left and down, close");
  // Backward and right dominate a small rise that stays below the threshold.
  rows = {ee(-.03, -.01, .002, 0), ee(-.03, -.01, .002, 0)};
  EXPECT_EQ(data::describe_motion(rows, 0, 2), "move the gripper backward and right");
  // The chunk is clipped at the episode's end; the command before it decides the event.
  rows = {ee(0, 0, 0, 0), ee(0, 0, .03, 1)};
  EXPECT_EQ(data::describe_motion(rows, 1, 10), "move the gripper up, open");
  rows = {ee(0, 0, 0, 1), ee(0, 0, 0, 1, 0.3)};
  EXPECT_EQ(data::describe_motion(rows, 0, 2), "turn the gripper left");
  EXPECT_EQ(data::describe_motion({ee(.001, 0, 0, 1)}, 0, 1), "hold still");
  const std::string bad = error_of([] { data::describe_motion({{0.1, 0.2}}, 0, 1); });
  EXPECT_NE(bad.find("row 0 has 2 values"), std::string::npos) << bad;
  EXPECT_NE(error_of([] { data::describe_motion({ee(0, 0, 0, 1)}, 3, 1); }).find("past the 1"),
            std::string::npos);
}

TEST(MotionSource, DescribesEachStepsChunkAndNeedsArmEpisodes) {
  const fs::path dir = fresh_dir("motion_source");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes").string();
  DataConfig data;
  SampleSpec spec = arm_spec();
  const SplitSources s = open_source({"motion", episodes, 1.0}, data, spec);
  ASSERT_GT(s.train->size(), 0u);
  std::set<std::string> texts;
  for (std::size_t i = 0; i < s.train->size(); ++i) {
    const Example e = s.train->get(i);
    EXPECT_TRUE(e.actions.empty());  // a language target, not a chunk
    EXPECT_FALSE(e.observation.instruction.empty());
    texts.insert(e.text);
  }
  // The scripted expert reaches out and down toward its object: not every chunk holds still.
  EXPECT_GT(texts.size(), 1u);
  bool moves = false;
  for (const auto& t : texts) moves = moves || t.rfind("move the gripper", 0) == 0;
  EXPECT_TRUE(moves);
  std::vector<float> chunk;
  std::vector<double> state;
  EXPECT_FALSE(s.train->action_sample(0, chunk, state));  // never fits the action normalizer
  const auto all = s.train->texts();
  EXPECT_TRUE(std::set<std::string>(all.begin(), all.end()).count(*texts.begin()));

  // Nav episodes have no end-effector deltas: refused, naming the missing rows.
  testing::record_twist_episodes(dir / "twist", 1);
  spec.action_dim = 2;
  const std::string err = error_of([&] {
    open_source({"motion", (dir / "twist").string(), 1.0}, data, spec);
  });
  EXPECT_NE(err.find("actions_ee_delta"), std::string::npos) << err;
}

std::vector<std::string> expert_recipe(const std::string& episodes, const std::string& queries) {
  return {"data.path=" + episodes,
          "policy.state_dim=7",
          "policy.action_dim=7",
          "policy.latent_queries=" + queries,
          "steps=4",
          "eval_every=4",
          "checkpoint_every=4",
          "stages=[{name: expert, steps: 4, data: [{kind: episodes, path: " + episodes +
              ", weight: 1}, {kind: motion, path: " + episodes + ", weight: 1}]}]"};
}

// The first training example of a tiny tabletop episode set (chunks of 4, 7-D actions).
Example first_example(const std::string& episodes) {
  const SampleSpec spec = arm_spec();
  return open_source({"episodes", episodes, 1.0}, DataConfig{}, spec).train->get(0);
}

TEST(LatentQueries, TheExpertReadsOnlyTheLatentActionsAfterAMotionMixStage) {
  const fs::path dir = fresh_dir("latent_queries");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes").string();
  TrainOptions quiet;
  quiet.progress = false;
  const TrainSummary s =
      Trainer(tiny_config("tiny_flow.yaml", expert_recipe(episodes, "6")), dir / "run", quiet)
          .run();
  EXPECT_EQ(s.steps, 4);
  EXPECT_TRUE(std::isfinite(s.last_loss));
  auto policy = policy::Policy::load(latest_checkpoint(dir / "run"));
  ASSERT_EQ(policy->config().latent_queries, 6);
  EXPECT_EQ(policy->model()->latent_queries.sizes(), (std::vector<std::int64_t>{6, 32}));

  const Example e = first_example(episodes);
  torch::NoGradGuard no_grad;
  // The head's context is the six latent actions: their final hidden states, and per backbone
  // layer the keys/values that layer makes of them.
  const policy::PolicyBatch batch = policy->make_batch({e.observation});
  const policy::HeadContext ctx = policy->encode_prefix(batch);
  EXPECT_EQ(ctx.length(), 6);
  EXPECT_EQ(ctx.prefix.sizes(), (std::vector<std::int64_t>{1, 6, 32}));
  ASSERT_EQ(ctx.prefix_kv.layers.size(), 1u);  // tiny_flow: one backbone layer
  EXPECT_EQ(ctx.prefix_kv.layers[0].key.size(2), 6);
  EXPECT_TRUE(ctx.prefix_kv.key_valid.all().item<bool>());
  // An untrained query row is the same in every prefix; its final state is not: it read the
  // image and the instruction.
  Observation other = e.observation;
  for (auto& px : other.images.at("front").pixels) px = static_cast<std::uint8_t>(255 - px);
  const policy::HeadContext ctx2 = policy->encode_prefix(policy->make_batch({other}));
  EXPECT_GT((ctx.prefix - ctx2.prefix).abs().max().item<double>(), 1e-4);

  // The chunk depends on the image through the queries: it changes with it.
  policy::EpisodeState a = policy->new_episode(3), b = policy->new_episode(3);
  const torch::Tensor ca = policy->act(e.observation, a).chunk.actions;
  const torch::Tensor cb = policy->act(other, b).chunk.actions;
  ASSERT_EQ(ca.sizes(), cb.sizes());
  EXPECT_GT((ca - cb).abs().max().item<double>(), 0.0);

  const std::string bad = error_of([&] {
    Trainer(tiny_config("tiny_flow.yaml", expert_recipe(episodes, "-1")), dir / "r2", quiet);
  });
  EXPECT_NE(bad.find("latent_queries"), std::string::npos) << bad;
  policy::PolicyConfig json = policy::PolicyConfig::preset("json");
  json.latent_queries = 4;
  const std::string no_expert = error_of([&] { json.validate(); });
  EXPECT_NE(no_expert.find("need head flow or diffusion"), std::string::npos) << no_expert;
}

TEST(LatentQueries, FilmAddsTheModulatedCameraTokensToTheExpertsContextAndTrains) {
  const fs::path dir = fresh_dir("latent_film");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes").string();
  std::vector<std::string> recipe = expert_recipe(episodes, "3");
  recipe.push_back("policy.expert_film=true");
  TrainOptions quiet;
  quiet.progress = false;
  Trainer(tiny_config("tiny_flow.yaml", recipe), dir / "run", quiet).run();
  auto policy = policy::Policy::load(latest_checkpoint(dir / "run"));
  ASSERT_TRUE(policy->config().expert_film);
  // FiLM starts as the identity (zero projection); four steps moved it.
  EXPECT_GT(policy->model()->expert_film->proj->weight.abs().max().item<double>(), 0.0);

  const Example e = first_example(episodes);
  torch::NoGradGuard no_grad;
  const policy::HeadContext ctx = policy->encode_prefix(policy->make_batch({e.observation}));
  // 16×16 images, 8×8 patches: 4 camera tokens after the 3 latent actions.
  EXPECT_EQ(ctx.length(), 3 + 4);
  EXPECT_EQ(ctx.prefix_kv.layers[0].key.size(2), 7);

  policy::PolicyConfig no_queries = policy->config();
  no_queries.latent_queries = 0;
  const std::string err = error_of([&] { no_queries.validate(); });
  EXPECT_NE(err.find("expert_film"), std::string::npos) << err;
}

// InstructVLA's two stages: the Expert (action LoRA, latent queries, motion labels), then the
// Generalist (language LoRA + gates beside the action LoRA, VLA-IT annotations in the mix),
// which moves nothing of the Expert.
TEST(Generalist, StageTwoTrainsOnlyTheLanguageAdaptersAndGates) {
  const fs::path dir = fresh_dir("generalist");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes", 3).string();
  std::vector<std::string> recipe = expert_recipe(episodes, "3");
  recipe.pop_back();
  const std::string lora =
      "{rank: 4, alpha: 8, target_modules: [backbone.*.q_proj, backbone.*.v_proj]}";
  recipe.push_back("checkpoint_every=1");
  recipe.push_back("keep_checkpoints=20");
  recipe.push_back("stages=[{name: expert, steps: 3, lora: " + lora +
                   ", trainable: [latent_queries, head], "
                   "data: [{kind: episodes, path: " +
                   episodes +
                   ", weight: 1}, {kind: motion, "
                   "path: " +
                   episodes + ", weight: 1}]}, {name: generalist, steps: 3, language_lora: " +
                   lora + ", data: [{kind: episodes, path: " + episodes +
                   ", weight: 1}, {kind: annotations, path: " + episodes + ", weight: 1}]}]");
  TrainOptions quiet;
  quiet.progress = false;
  const TrainSummary s = Trainer(tiny_config("tiny_flow.yaml", recipe), dir / "run", quiet).run();
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_EQ(s.stages[1].parameters.trainable,
            s.stages[1].parameters.adapter - s.stages[0].parameters.adapter);
  const fs::path ck = dir / "run" / "checkpoints";
  const auto expert = safetensors::load(ck / "step_000003" / "model.safetensors");
  const auto generalist = safetensors::load(ck / "step_000006" / "model.safetensors");
  int language = 0, moved = 0;
  for (const auto& [name, t] : generalist) {
    const bool language_side = name.find("lora_lang_") != std::string::npos ||
                               name.find("lora_gate.") != std::string::npos;
    if (language_side) {
      ++language;
      moved += t.abs().max().item<double>() > 0 ? 1 : 0;  // B' and the gate start at zero
      continue;
    }
    ASSERT_TRUE(expert.count(name)) << name;
    EXPECT_TRUE(torch::equal(t, expert.at(name))) << name << " changed in the generalist stage";
  }
  EXPECT_EQ(language, 2 * 4);  // q and v of the one backbone layer: A', B', gate w, gate b
  EXPECT_EQ(moved, language);
  auto policy = policy::Policy::load(ck / "step_000006");
  EXPECT_TRUE(policy->config().language_lora.enabled());
  torch::NoGradGuard no_grad;
  const Example e = first_example(episodes);
  EXPECT_TRUE(std::isfinite(policy->encode_prefix(policy->make_batch({e.observation}))
                                .prefix.abs()
                                .max()
                                .item<double>()));

  policy::PolicyConfig no_action = policy->config();
  no_action.lora = nn::LoraConfig::disabled();
  const std::string err = error_of([&] { no_action.validate(); });
  EXPECT_NE(err.find("beside a plain action adapter"), std::string::npos) << err;
}

// VLA-IT annotations (seed 002 stage 2): the tabletop recorder's four types become text examples
// on each episode's first frame; malformed annotations are named.
TEST(AnnotationSource, GivesTheFourVlaItTypesOnTheFirstFrame) {
  const fs::path dir = fresh_dir("annotation_source");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes", 3).string();
  SampleSpec spec = arm_spec();
  DataConfig data;
  data.test_fraction = 0.34;  // one of the three episodes
  const SplitSources s = open_source({"annotations", episodes, 1.0}, data, spec);
  std::map<std::string, int> types;
  std::set<std::string> prompts;
  const std::size_t n = s.train->size();
  ASSERT_GT(n, 0u);
  for (std::size_t i = 0; i < n; ++i) {
    const Example e = s.train->get(i);
    EXPECT_TRUE(e.actions.empty());
    EXPECT_FALSE(e.text.empty());
    prompts.insert(e.observation.instruction);
    if (e.observation.instruction == kCaptionPrompt) ++types["caption"];
    if (e.text.rfind("Rewritten: ", 0) == 0) ++types["rewrite"];
    if (e.text.rfind("Task: ", 0) == 0) ++types["context"];
  }
  EXPECT_EQ(types["caption"], 2);  // one per training episode
  EXPECT_GE(types["rewrite"], 2);
  EXPECT_EQ(types["context"], 2);
  EXPECT_GT(n, 2u * 3u + static_cast<std::size_t>(types["rewrite"]));  // and the QA pairs
  EXPECT_GT(s.test->size(), 0u);

  data::Episode ep;
  ep.instruction = "Put the red cube in the bin.";
  ep.annotations = R"({"caption": "a table", "qa": [{"question": "How many?"}]})";
  const std::string err = error_of([&] { annotation_rows(ep, 0, "episode 0"); });
  EXPECT_NE(err.find("annotations.qa[0] lacks a question or answer"), std::string::npos) << err;
  ep.annotations = "{not json";
  EXPECT_NE(error_of([&] { annotation_rows(ep, 0, "episode 0"); }).find("not JSON"),
            std::string::npos);
  ep.annotations = R"({"caption": "a table", "context_instruction": "I am thirsty."})";
  const auto rows = annotation_rows(ep, 0, "episode 0");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].prompt, "I am thirsty.");
  EXPECT_EQ(rows[1].answer, "Task: Put the red cube in the bin.");

  // Nav episodes carry no annotations: refused, naming the kind.
  testing::record_twist_episodes(dir / "twist", 1);
  spec.action_dim = 2;
  const std::string none = error_of([&] {
    open_source({"annotations", (dir / "twist").string(), 1.0}, data, spec);
  });
  EXPECT_NE(none.find("holds no annotations"), std::string::npos) << none;
}

// Data kind `thought`: the episodes' action chunks, each instruction followed by a response the
// episode's rewrite / context annotations give (what a policy that thinks first then reads).
TEST(ThoughtSource, ActionChunksUnderTheInstructionAndAResponse) {
  const fs::path dir = fresh_dir("thought_source");
  const std::string episodes = testing::record_tabletop_episodes(dir / "episodes", 2).string();
  SampleSpec spec = arm_spec();
  DataConfig data;
  const SplitSources plain = open_source({"episodes", episodes, 1.0}, data, spec);
  const SplitSources thought = open_source({"thought", episodes, 1.0}, data, spec);
  ASSERT_EQ(thought.train->size(), plain.train->size());
  std::set<std::string> instructions;
  int rewrites = 0, contexts = 0;
  for (std::size_t i = 0; i < thought.train->size(); ++i) {
    const Example t = thought.train->get(i), p = plain.train->get(i);
    EXPECT_EQ(t.actions, p.actions);
    ASSERT_FALSE(t.actions.empty());
    const std::string& text = t.observation.instruction;
    instructions.insert(text);
    if (text.rfind(p.observation.instruction + " Rewritten: ", 0) == 0) ++rewrites;
    if (text.find(" Task: " + p.observation.instruction) != std::string::npos) ++contexts;
  }
  EXPECT_GT(rewrites, 0);
  EXPECT_GT(contexts, 0);
  EXPECT_EQ(rewrites + contexts, static_cast<int>(thought.train->size()));
  EXPECT_GT(instructions.size(), 2u);  // several responses per episode
  const std::vector<std::string> texts = thought.train->texts();
  for (const std::string& i : instructions) {
    EXPECT_NE(std::find(texts.begin(), texts.end(), i), texts.end()) << i;  // for the tokenizer
  }

  testing::record_twist_episodes(dir / "twist", 1);
  spec.action_dim = 2;
  const std::string none = error_of([&] {
    open_source({"thought", (dir / "twist").string(), 1.0}, data, spec);
  });
  EXPECT_NE(none.find("no rewritten command or context annotation"), std::string::npos) << none;
}

}  // namespace
}  // namespace vla::train
