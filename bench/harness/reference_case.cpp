#include "harness/reference_case.h"

#include <ATen/CPUGeneratorImpl.h>

#include "vla/core/error.h"
#include "vla/core/safetensors_torch.h"

namespace vla::bench {

ReferenceCase write_reference_case(const policy::Policy& policy, const Observation& observation,
                                   std::uint64_t seed, const std::filesystem::path& dir) {
  const auto& c = policy.config();
  if (c.head != "flow" && !(c.head == "token" && c.token.temperature <= 0)) {
    throw_invalid_argument("reference case: head '" + c.head +
                           "' is not deterministic here (use flow, or token with temperature 0)");
  }
  torch::NoGradGuard no_grad;
  std::filesystem::create_directories(dir);
  ReferenceCase rc{dir / "model", dir / "inputs.safetensors", {}};
  policy.save(rc.model_dir);

  auto episode = policy.new_episode(seed);
  rc.actions = policy.act(observation, episode).chunk.actions.clone();

  // The flow head's first draw from the episode generator is its noise (FlowMatchingHead::sample
  // at batch 1): replay it from a generator with the same seed.
  auto replay = at::detail::createCPUGenerator(seed);
  torch::Tensor noise = torch::randn({1, c.chunk_size, c.action_dim}, replay, torch::kFloat);

  policy::PolicyBatch batch = policy.make_batch({observation});
  policy::HeadContext ctx = policy.encode_prefix(batch);
  safetensors::NamedTensors t;
  if (batch.images.defined()) t.emplace_back("images", batch.images);
  if (batch.state.defined()) t.emplace_back("state", batch.state);
  if (batch.text_ids.defined()) {
    t.emplace_back("text_ids", batch.text_ids);
    t.emplace_back("text_valid", batch.text_valid);
  }
  t.emplace_back("noise", noise);
  t.emplace_back("expected_actions", rc.actions);
  for (std::size_t i = 0; i < ctx.prefix_kv.layers.size(); ++i) {
    const std::string p = "expected_kv." + std::to_string(i);
    t.emplace_back(p + ".key", ctx.prefix_kv.layers[i].key);
    t.emplace_back(p + ".value", ctx.prefix_kv.layers[i].value);
  }
  safetensors::save(rc.inputs, t, {{"format", "libvla-reference-inputs"}});
  return rc;
}

double write_train_case(const policy::Policy& policy, const std::vector<Observation>& observations,
                        const std::filesystem::path& file) {
  const auto& c = policy.config();
  if (observations.empty()) throw_invalid_argument("write_train_case: no observations");
  torch::manual_seed(3);
  std::vector<torch::Tensor> actions;
  for (std::size_t i = 0; i < observations.size(); ++i)
    actions.push_back(torch::randn({c.chunk_size, c.action_dim}));
  policy::PolicyBatch b = policy.make_batch(observations, actions);
  torch::manual_seed(4);
  const double loss = policy.loss(b).item<double>();
  torch::NoGradGuard no_grad;
  torch::Tensor norm = policy.model()->action_normalizer->normalize(b.actions).to(torch::kFloat);
  safetensors::NamedTensors t;
  if (b.images.defined()) t.emplace_back("images", b.images);
  if (b.state.defined()) t.emplace_back("state", b.state);
  if (b.text_ids.defined()) {
    t.emplace_back("text_ids", b.text_ids);
    t.emplace_back("text_valid", b.text_valid);
  }
  t.emplace_back("actions_norm", norm.contiguous());
  t.emplace_back("expected_loss", torch::tensor({static_cast<float>(loss)}));
  std::filesystem::create_directories(file.parent_path());
  safetensors::save(file, t, {{"format", "libvla-reference-train"}});
  return loss;
}

double write_train_case(const policy::Policy& policy, const Observation& observation,
                        std::int64_t batch, const std::filesystem::path& file) {
  if (batch < 1)
    throw_invalid_argument("write_train_case: batch must be >= 1, got " + std::to_string(batch));
  return write_train_case(
      policy, std::vector<Observation>(static_cast<std::size_t>(batch), observation), file);
}

}  // namespace vla::bench
