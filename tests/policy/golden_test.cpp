// Golden outputs per head (tests/golden/README.md): for every head of the registry, a tiny
// fixed-seed checkpoint (tests/golden/<head>/policy, as Policy::save writes it) and
// expected.safetensors (a fixed observation, a two-example batch, and what the policy gave for
// them). The checks: create(config, seed) draws exactly those weights, the loaded checkpoint's
// act() gives those actions / that command text, and one SGD step gives those losses. They catch
// an accidental change of the initialisation, of an RNG stream, of sampling or of a loss.
//
// VLA_GOLDEN_UPDATE=1 regenerates the files (then checks them); VLA_GOLDEN_DIR=<dir> reads and
// writes another directory instead of the committed one (determinism checks).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "vla/core/config_json.h"
#include "vla/core/error.h"
#include "vla/core/file_io.h"
#include "vla/core/rng_torch.h"
#include "vla/core/safetensors_torch.h"
#include "vla/policy/heads/registry.h"
#include "vla/policy/json_command.h"
#include "vla/policy/policy.h"
#include "vla/text/bpe_trainer.h"

namespace vla::policy {
namespace {

namespace fs = std::filesystem;

// Tolerances. Weights: libtorch's randn/uniform take a vectorised path chosen by the CPU, whose
// rounding may differ in the last bit between machines; any change of the init or of its random
// stream moves weights by far more (1e-3 or more). Outputs and losses: 1e-5 absolute, above the
// last bits another thread count or BLAS kernel changes (4.8e-7 measured on 2 threads, see the
// README), far below any change of numbers.
constexpr double kWeightTolerance = 1e-6;
constexpr double kOutputTolerance = 1e-5;

// The seeds the goldens were made with, recorded in expected.safetensors' metadata too.
constexpr std::uint64_t kSamplingSeed = 5;
constexpr std::uint64_t kLossSeed = 6;
constexpr double kSgdLearningRate = 0.01;
constexpr int kActCalls = 2;  // two calls on one episode: the second reads the advanced RNG

// Distinct per head, none 0 (Policy::load creates with seed 0 before it copies the weights in).
std::uint64_t init_seed(const std::string& head) {
  static const std::map<std::string, std::uint64_t> seeds = {
      {"flow", 11}, {"diffusion", 12}, {"token", 13}, {"json", 14}};
  auto it = seeds.find(head);
  return it == seeds.end() ? 15 : it->second;
}

fs::path golden_root() {
  if (const char* dir = std::getenv("VLA_GOLDEN_DIR"); dir != nullptr && *dir != '\0') return dir;
  return fs::path(VLA_TEST_DATA_DIR).parent_path() / "golden";
}

bool updating() {
  const char* v = std::getenv("VLA_GOLDEN_UPDATE");
  return v != nullptr && std::string(v) == "1";
}

std::string regenerate_hint() {
  return "\n(an intended change of numbers? regenerate with VLA_GOLDEN_UPDATE=1 "
         "build/tests/policy/policy_tests --gtest_filter='Heads/Golden.*' and say so in the "
         "commit message; see tests/golden/README.md)";
}

// ---- What the goldens are made of (only read when regenerating). ----

// PolicyConfig::preset(head) shrunk so a checkpoint is tens of KB: 8² images in 4² patches, a
// 16-wide ViT, backbone and expert, 4 × 2 chunks with a 3-D state (json: the preset's 1 × 2, no
// state).
PolicyConfig golden_config(const std::string& head) {
  PolicyConfig c = PolicyConfig::preset(head);
  c.image_size = 8;
  c.vit.image_size = 8;
  c.vit.patch_size = 4;
  c.vit.hidden_size = 16;
  c.vit.num_layers = 1;
  c.vit.num_heads = 2;
  c.vit.intermediate_size = 32;
  c.backbone.vocab_size = 8;  // grows to the tokenizer's
  c.backbone.hidden_size = 16;
  c.backbone.intermediate_size = 32;
  c.backbone.num_layers = 2;
  c.backbone.num_heads = 4;
  c.backbone.num_kv_heads = 2;
  c.max_instruction_tokens = 12;
  c.expert.hidden_size = 16;
  c.expert.intermediate_size = 32;
  c.flow.steps = 4;
  c.diffusion.train_steps = 20;
  c.diffusion.sample_steps = 4;
  c.token.bins = 16;
  if (head == "json") {
    c.json.samples = 3;  // sampled at the preset's temperature, then voted
  } else {
    c.state_dim = 3;
    c.chunk_size = 4;
    c.action_dim = 2;
  }
  c.validate();
  return c;
}

std::vector<std::string> golden_commands() {
  return {JsonCommand{JsonCommand::Kind::kMove, 1.25, 0, false}.to_json_text(),
          JsonCommand{JsonCommand::Kind::kRotate, 0, 30, true}.to_json_text()};
}

std::string golden_instruction(int index) {
  return index % 2 == 0 ? "go to the red ball" : "find the medical kit and move to it";
}

// A byte-level BPE with few merges (its embedding rows dominate the checkpoint's size).
std::string golden_tokenizer_json() {
  std::vector<std::string> corpus;
  for (int i = 0; i < 20; ++i) {
    corpus.push_back(JsonCommand{JsonCommand::Kind::kMove, 0.25 * i, 0, false}.to_json_text());
    corpus.push_back(
        JsonCommand{JsonCommand::Kind::kRotate, 0, 10.0 * (i % 4 + 1), i % 2 == 0}.to_json_text());
    corpus.push_back(golden_instruction(0));
    corpus.push_back(golden_instruction(1));
  }
  text::BpeTrainerConfig cfg;
  cfg.vocab_size = 280;
  cfg.special_tokens = {"<|endoftext|>"};
  return text::train_bpe_tokenizer_json(corpus, cfg);
}

// Observation `index` (0: the one act() sees; 1, 2: the training batch), from formulas. The image
// is 10² so that make_batch's resize to 8² is part of what is checked.
Observation golden_observation(const PolicyConfig& c, int index) {
  Observation o;
  Image img(10, 10, 3);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      img.at(x, y, 0) = static_cast<std::uint8_t>((x * 13 + y * 3 + 70 * index) & 255);
      img.at(x, y, 1) = static_cast<std::uint8_t>((y * 11 + 40 * index) & 255);
      img.at(x, y, 2) = static_cast<std::uint8_t>(((x ^ y) * 9 + 25 * index) & 255);
    }
  }
  for (const auto& cam : c.cameras) o.images[cam] = img;
  for (std::int64_t i = 0; i < c.state_dim; ++i) o.state.push_back(0.4 * (i + 1) - 0.3 * index);
  o.instruction = golden_instruction(index);
  o.time_s = 0.5;
  return o;
}

torch::Tensor golden_chunk(const PolicyConfig& c, int index) {
  torch::Tensor t =
      torch::arange(c.chunk_size * c.action_dim, torch::kFloat).view({c.chunk_size, c.action_dim});
  return torch::sin(t * 0.7 + index) * (0.5 + 0.25 * index);
}

// ---- expected.safetensors <-> values. ----

// The contents of one expected.safetensors: tensors and string metadata by name.
struct GoldenFile {
  std::map<std::string, torch::Tensor> tensors;
  std::map<std::string, std::string> metadata;

  const torch::Tensor& tensor(const std::string& name) const {
    auto it = tensors.find(name);
    if (it == tensors.end()) throw_bad_file("expected.safetensors has no tensor '" + name + "'");
    return it->second;
  }
  const std::string& meta(const std::string& key) const {
    auto it = metadata.find(key);
    if (it == metadata.end()) throw_bad_file("expected.safetensors has no metadata '" + key + "'");
    return it->second;
  }
  std::uint64_t seed(const std::string& key) const { return std::stoull(meta(key)); }
};

fs::path head_dir(const std::string& head) {
  return golden_root() / head;
}
fs::path policy_dir(const std::string& head) {
  return head_dir(head) / "policy";
}

GoldenFile read_golden(const std::string& head) {
  const fs::path file = head_dir(head) / "expected.safetensors";
  if (!fs::exists(file)) throw_bad_file(file.string() + " is missing" + regenerate_hint());
  GoldenFile g;
  g.tensors = safetensors::load(file);
  g.metadata = safetensors::File::open(file).metadata();
  return g;
}

void write_golden(const std::string& head, const GoldenFile& g) {
  safetensors::NamedTensors t(g.tensors.begin(), g.tensors.end());
  safetensors::save(head_dir(head) / "expected.safetensors", t, g.metadata);
}

torch::Tensor image_tensor(const Image& img) {
  return torch::from_blob(const_cast<std::uint8_t*>(img.pixels.data()),
                          {img.height, img.width, img.channels}, torch::kUInt8)
      .clone();
}

Image tensor_image(const torch::Tensor& t) {
  Image img(static_cast<int>(t.size(1)), static_cast<int>(t.size(0)), static_cast<int>(t.size(2)));
  const torch::Tensor c = t.contiguous();
  std::copy(c.data_ptr<std::uint8_t>(), c.data_ptr<std::uint8_t>() + c.numel(), img.pixels.begin());
  return img;
}

// Observation `prefix` ("obs", "batch.0", "batch.1") of the golden, shaped for config `c`.
Observation read_observation(const GoldenFile& g, const PolicyConfig& c,
                             const std::string& prefix) {
  Observation o;
  for (const auto& cam : c.cameras) o.images[cam] = tensor_image(g.tensor(prefix + ".image"));
  if (c.state_dim > 0) {
    const torch::Tensor s = g.tensor(prefix + ".state").contiguous();
    o.state.assign(s.data_ptr<double>(), s.data_ptr<double>() + s.numel());
  }
  o.instruction = g.meta(prefix + ".instruction");
  o.time_s = std::stod(g.meta(prefix + ".time_s"));
  return o;
}

void add_observation(GoldenFile& g, const PolicyConfig& c, const Observation& o,
                     const std::string& prefix) {
  g.tensors[prefix + ".image"] = image_tensor(o.images.at(c.cameras.front()));
  if (c.state_dim > 0) g.tensors[prefix + ".state"] = torch::tensor(o.state, torch::kDouble);
  g.metadata[prefix + ".instruction"] = o.instruction;
  g.metadata[prefix + ".time_s"] = std::to_string(o.time_s);
}

// The committed batch: observations batch.0/1 with their chunks (continuous heads) or commands.
PolicyBatch read_batch(const Policy& p, const GoldenFile& g) {
  const PolicyConfig& c = p.config();
  const std::vector<Observation> obs = {read_observation(g, c, "batch.0"),
                                        read_observation(g, c, "batch.1")};
  if (c.head == "json") {
    return p.make_batch(obs, {}, {g.meta("batch.0.command"), g.meta("batch.1.command")});
  }
  const torch::Tensor a = g.tensor("batch.actions");
  return p.make_batch(obs, {a[0], a[1]});
}

// The loss of `batch`, one SGD step on it, the loss again (the same noise): [2] float.
torch::Tensor train_step_losses(Policy& p, const PolicyBatch& batch, std::uint64_t seed) {
  p.model()->train();
  std::vector<torch::Tensor> params;
  for (auto& t : p.model()->parameters()) {
    if (t.requires_grad()) params.push_back(t);
  }
  torch::optim::SGD sgd(params, torch::optim::SGDOptions(kSgdLearningRate));
  sgd.zero_grad();
  torch::Tensor before = p.loss(batch, make_torch_generator(seed));
  before.backward();
  sgd.step();
  torch::Tensor after;
  {
    torch::NoGradGuard no_grad;
    after = p.loss(batch, make_torch_generator(seed));
  }
  p.model()->eval();
  return torch::stack({before.detach(), after.detach()});
}

// Sets libtorch's intra-op threads for a scope (goldens are made on 1; the checks run on 1 and
// on 2).
class ThreadCount {
 public:
  explicit ThreadCount(int n) : before_(at::get_num_threads()) { at::set_num_threads(n); }
  ~ThreadCount() { at::set_num_threads(before_); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;

 private:
  int before_;
};

// Rewrites tests/golden/<head>: the checkpoint, the inputs, then what the loaded checkpoint gives
// for them (through the same functions the checks use).
void regenerate(const std::string& head) {
  const ThreadCount single(1);
  const fs::path dir = head_dir(head);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const PolicyConfig c = golden_config(head);
  const std::vector<Observation> batch_obs = {golden_observation(c, 1), golden_observation(c, 2)};
  GoldenFile g;
  g.metadata = {{"format", "libvla-golden"},
                {"head", head},
                {"init_seed", std::to_string(init_seed(head))},
                {"sampling_seed", std::to_string(kSamplingSeed)},
                {"loss_seed", std::to_string(kLossSeed)},
                {"act_calls", std::to_string(kActCalls)},
                {"torch_threads", "1"},
                {"sgd_learning_rate", std::to_string(kSgdLearningRate)}};
  add_observation(g, c, golden_observation(c, 0), "obs");
  add_observation(g, c, batch_obs[0], "batch.0");
  add_observation(g, c, batch_obs[1], "batch.1");
  if (head == "json") {
    g.metadata["batch.0.command"] = golden_commands()[0];
    g.metadata["batch.1.command"] = golden_commands()[1];
  } else {
    g.tensors["batch.actions"] = torch::stack({golden_chunk(c, 1), golden_chunk(c, 2)});
  }

  auto created = Policy::create(c, golden_tokenizer_json(), init_seed(head));
  if (head != "json") {
    // Non-trivial normalizers, so that their use is checked too.
    created->fit_normalizers(g.tensor("batch.actions"), created->make_batch(batch_obs).state);
  }
  created->model()->eval();
  created->save(policy_dir(head));

  const auto loaded = Policy::load(policy_dir(head));
  const Observation obs = read_observation(g, loaded->config(), "obs");
  if (loaded->config().use_instruction)
    g.tensors["obs.text_ids"] = loaded->make_batch({obs}).text_ids;
  EpisodeState episode = loaded->new_episode(kSamplingSeed);
  for (int call = 0; call < kActCalls; ++call) {
    const PolicyOutput out = loaded->act(obs, episode);
    g.tensors["act." + std::to_string(call) + ".actions"] = out.chunk.actions;
    if (out.command) g.metadata["act." + std::to_string(call) + ".command_text"] = out.command_text;
  }
  auto trainable = Policy::load_for_training(policy_dir(head));
  const PolicyBatch batch = read_batch(*trainable, g);
  if (batch.text_ids.defined()) g.tensors["batch.text_ids"] = batch.text_ids;
  g.tensors["train.losses"] = train_step_losses(*trainable, batch, kLossSeed);
  write_golden(head, g);
}

// ---- Comparisons. ----

// "" when `actual` matches `expected` (shape, dtype, |a − e| ≤ atol + rtol·|e|), else what differs.
std::string mismatch(const std::string& what, const torch::Tensor& actual,
                     const torch::Tensor& expected, double atol, double rtol) {
  if (actual.sizes() != expected.sizes() || actual.scalar_type() != expected.scalar_type()) {
    return what + " is " + c10::str(actual.sizes()) + " " + c10::toString(actual.scalar_type()) +
           ", the golden " + c10::str(expected.sizes()) + " " +
           c10::toString(expected.scalar_type());
  }
  if (!actual.is_floating_point()) {
    return torch::equal(actual, expected)
               ? ""
               : what + " differs: " + c10::str(actual) + " vs the golden " + c10::str(expected);
  }
  if (torch::allclose(actual, expected, rtol, atol)) return "";
  std::ostringstream out;
  out << what << " differs from the golden by up to " << std::setprecision(3)
      << (actual - expected).abs().max().item<double>() << " (tolerance " << atol << ")";
  return out.str();
}

PolicyConfig committed_config(const std::string& head) {
  const fs::path file = policy_dir(head) / "config.json";
  return config::from_json<PolicyConfig>(nlohmann::json::parse(read_file(file)), file.string());
}

std::string committed_tokenizer(const std::string& head) {
  const fs::path file = policy_dir(head) / "tokenizer.json";
  return fs::exists(file) ? read_file(file) : std::string();
}

class Golden : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    static std::set<std::string> regenerated;
    if (updating() && regenerated.insert(GetParam()).second) {
      regenerate(GetParam());
      std::printf("rewrote %s\n", head_dir(GetParam()).string().c_str());
    }
  }
};

// Catches a change of the initialisation or of its random stream (Policy::create's generator).
TEST_P(Golden, CreateWithTheCommittedSeedGivesTheCommittedWeights) {
  const std::string head = GetParam();
  const auto g = read_golden(head);
  auto p = Policy::create(committed_config(head), committed_tokenizer(head), g.seed("init_seed"));
  if (head != "json") {
    const Observation b0 = read_observation(g, p->config(), "batch.0");
    const Observation b1 = read_observation(g, p->config(), "batch.1");
    p->fit_normalizers(g.tensor("batch.actions"), p->make_batch({b0, b1}).state);
  }
  auto committed = safetensors::load(policy_dir(head) / "model.safetensors");
  std::set<std::string> names;
  for (const auto& [name, t] : p->state_tensors()) {
    names.insert(name);
    auto it = committed.find(name);
    if (it == committed.end()) {
      ADD_FAILURE() << head << ": the committed checkpoint has no tensor '" << name << "'"
                    << regenerate_hint();
      continue;
    }
    const std::string m = mismatch(head + " weight '" + name + "'", t.detach(), it->second,
                                   kWeightTolerance, kWeightTolerance);
    EXPECT_EQ(m, "") << regenerate_hint();
  }
  for (const auto& [name, t] : committed) {
    EXPECT_EQ(names.count(name), 1u)
        << head << ": create() makes no tensor '" << name << "'" << regenerate_hint();
  }
}

// Catches a change of the forward pass, of the head's sampling or of how act() draws from the
// episode's generator. The JSON head's command text must be equal (it is discrete).
TEST_P(Golden, ActOnTheCommittedObservationGivesTheCommittedActions) {
  const std::string head = GetParam();
  const auto g = read_golden(head);
  const auto p = Policy::load(policy_dir(head));
  const Observation obs = read_observation(g, p->config(), "obs");
  if (p->config().use_instruction) {
    EXPECT_EQ(mismatch(head + " instruction token ids", p->make_batch({obs}).text_ids,
                       g.tensor("obs.text_ids"), 0, 0),
              "")
        << regenerate_hint();
  }
  const int calls = std::stoi(g.meta("act_calls"));
  for (const int threads : {1, 2}) {
    const ThreadCount tc(threads);
    EpisodeState episode = p->new_episode(g.seed("sampling_seed"));
    for (int call = 0; call < calls; ++call) {
      const std::string key = "act." + std::to_string(call);
      const PolicyOutput out = p->act(obs, episode);
      const std::string where = head + " act() call " + std::to_string(call) + " on " +
                                std::to_string(threads) + " thread(s): ";
      EXPECT_EQ(mismatch(where + "actions", out.chunk.actions, g.tensor(key + ".actions"),
                         kOutputTolerance, 0),
                "")
          << regenerate_hint();
      if (head == "json") {
        EXPECT_EQ(out.command_text, g.meta(key + ".command_text")) << where << regenerate_hint();
      }
    }
  }
}

// Catches a change of a loss, of its noise stream (flow times, diffusion steps) or of backward.
TEST_P(Golden, OneTrainingStepGivesTheCommittedLosses) {
  const std::string head = GetParam();
  const auto g = read_golden(head);
  for (const int threads : {1, 2}) {
    const ThreadCount tc(threads);
    auto p = Policy::load_for_training(policy_dir(head));  // fresh weights: the step moves them
    const PolicyBatch batch = read_batch(*p, g);
    if (batch.text_ids.defined()) {
      EXPECT_EQ(
          mismatch(head + " batch token ids", batch.text_ids, g.tensor("batch.text_ids"), 0, 0), "")
          << regenerate_hint();
    }
    EXPECT_EQ(mismatch(head + " losses [before, after one SGD step] on " + std::to_string(threads) +
                           " thread(s)",
                       train_step_losses(*p, batch, g.seed("loss_seed")), g.tensor("train.losses"),
                       kOutputTolerance, 0),
              "")
        << regenerate_hint();
  }
}

INSTANTIATE_TEST_SUITE_P(Heads, Golden, ::testing::ValuesIn(head_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace vla::policy
