#include "vla/train/audio_text_model.h"

#include <algorithm>
#include <cmath>

#include "vla/nn/attention_mask.h"

namespace vla::train {

torch::Tensor in_batches(const torch::Tensor& input, std::int64_t batch,
                         const std::function<torch::Tensor(const torch::Tensor&)>& f) {
  std::vector<torch::Tensor> parts;
  for (std::int64_t i = 0; i < input.size(0); i += batch) {
    parts.push_back(f(input.slice(0, i, std::min(i + batch, input.size(0)))));
  }
  return torch::cat(parts, 0);
}

torch::Tensor pad_token_rows(const std::vector<std::vector<text::TokenId>>& rows) {
  std::size_t width = 1;
  for (const auto& r : rows) width = std::max(width, r.size());
  torch::Tensor out =
      torch::full({static_cast<std::int64_t>(rows.size()), static_cast<std::int64_t>(width)}, -1,
                  torch::kInt64);
  auto a = out.accessor<std::int64_t, 2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < rows[i].size(); ++j) {
      a[static_cast<std::int64_t>(i)][static_cast<std::int64_t>(j)] = rows[i][j];
    }
  }
  return out;
}

AudioTextModelImpl::AudioTextModelImpl(nn::AudioEncoder audio_encoder,
                                       const nn::AudioPrefixConfig& prefix_config,
                                       const nn::LlamaConfig& lm_config) {
  encoder = register_module("encoder", std::move(audio_encoder));
  lm = register_module("lm", nn::LlamaForCausalLM(lm_config));
  prefix = register_module(
      "prefix", nn::AudioPrefix(prefix_config, encoder->config().embed_dim, lm_config.hidden_size));
  logit_scale = register_parameter("logit_scale", torch::full({}, std::log(1.0 / 0.07)));
  for (auto& p : encoder->parameters()) p.set_requires_grad(false);
}

torch::Tensor AudioTextModelImpl::encode_frames(const torch::Tensor& waves) {
  torch::NoGradGuard no_grad;
  encoder->eval();
  return encoder->forward(waves).frames;
}

torch::Tensor AudioTextModelImpl::run(const torch::Tensor& prefix_embeds,
                                      const torch::Tensor& ids) {
  const std::int64_t b = ids.defined() ? ids.size(0) : prefix_embeds.size(0);
  const std::int64_t p = prefix_embeds.defined() ? prefix_embeds.size(1) : 0;
  const std::int64_t t = ids.defined() ? ids.size(1) : 0;
  std::vector<torch::Tensor> parts;
  if (p > 0) parts.push_back(prefix_embeds);
  torch::Tensor valid = torch::ones({b, p}, torch::kBool);
  if (t > 0) {
    parts.push_back(lm->embed(ids.clamp_min(0)));
    valid = torch::cat({valid, ids >= 0}, 1);
  }
  // The audio tokens form one bidirectional block (id 0); text tokens are causal after it.
  torch::Tensor blocks =
      torch::cat({torch::zeros({p}, torch::kInt64), torch::arange(1, t + 1, torch::kInt64)})
          .unsqueeze(0)
          .expand({b, p + t});
  const torch::Tensor mask = nn::block_attention_mask(blocks, valid);
  const torch::Tensor positions =
      torch::arange(p + t, torch::kInt64).unsqueeze(0).expand({b, p + t});
  return lm->forward_embeds(torch::cat(parts, 1), positions, mask, nullptr, nullptr);
}

torch::Tensor AudioTextModelImpl::audio_embedding(const torch::Tensor& frames) {
  return run(prefix->forward(frames), {}).mean(1);
}

torch::Tensor AudioTextModelImpl::text_embedding(const torch::Tensor& ids) {
  const torch::Tensor hidden = run({}, ids);
  const torch::Tensor valid = (ids >= 0).to(hidden.dtype()).unsqueeze(2);
  return (hidden * valid).sum(1) / valid.sum(1).clamp_min(1.0);
}

torch::Tensor AudioTextModelImpl::caption_loss(const torch::Tensor& frames,
                                               const std::vector<text::TokenId>& anchor,
                                               const torch::Tensor& targets) {
  const std::int64_t b = targets.size(0), a = static_cast<std::int64_t>(anchor.size());
  std::vector<std::int64_t> anchor64(anchor.begin(), anchor.end());
  const torch::Tensor anchor_ids =
      torch::tensor(anchor64, torch::kInt64).unsqueeze(0).expand({b, a});
  // Inputs: anchor + targets without their last column; position i predicts input i + 1.
  const torch::Tensor inputs = torch::cat(
      {anchor_ids, targets.index({torch::indexing::Slice(), torch::indexing::Slice(0, -1)})}, 1);
  const torch::Tensor audio = prefix->forward(frames);
  const std::int64_t p = audio.size(1);
  const torch::Tensor hidden = run(audio, inputs);
  // Hidden states at the last anchor token and after it predict the targets.
  const torch::Tensor h = hidden.index(
      {torch::indexing::Slice(), torch::indexing::Slice(p + a - 1, p + a - 1 + targets.size(1))});
  const torch::Tensor logits = lm->logits(h);
  return torch::nn::functional::cross_entropy(
      logits.reshape({-1, logits.size(-1)}), targets.reshape({-1}),
      torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-1));
}

std::vector<text::TokenId> AudioTextModelImpl::generate(const torch::Tensor& frames,
                                                        const std::vector<text::TokenId>& anchor,
                                                        text::TokenId stop,
                                                        std::int64_t max_tokens) {
  torch::NoGradGuard no_grad;
  const torch::Tensor audio = prefix->forward(frames);
  std::vector<text::TokenId> tokens = anchor, out;
  for (std::int64_t i = 0; i < max_tokens; ++i) {
    std::vector<std::int64_t> ids(tokens.begin(), tokens.end());
    const torch::Tensor hidden = run(audio, torch::tensor(ids, torch::kInt64).unsqueeze(0));
    const auto next = static_cast<text::TokenId>(
        lm->logits(hidden.select(1, -1)).argmax(-1).item<std::int64_t>());
    if (next == stop) break;
    tokens.push_back(next);
    out.push_back(next);
  }
  return out;
}

torch::Tensor AudioTextModelImpl::text_lm_loss(const torch::Tensor& ids) {
  const torch::Tensor inputs = ids.index({torch::indexing::Slice(), torch::indexing::Slice(0, -1)});
  const torch::Tensor targets = ids.index({torch::indexing::Slice(), torch::indexing::Slice(1)});
  const torch::Tensor logits = lm->logits(run({}, inputs));
  return torch::nn::functional::cross_entropy(
      logits.reshape({-1, logits.size(-1)}), targets.reshape({-1}),
      torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-1));
}

}  // namespace vla::train
