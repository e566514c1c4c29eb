#include "vla/nn/latent_action_model.h"

#include <string>

#include "vla/core/error.h"

namespace vla::nn {

namespace {

torch::nn::Conv2d lam_down_conv(std::int64_t in, std::int64_t out) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 4).stride(2).padding(1));
}

torch::nn::ConvTranspose2d lam_up_conv(std::int64_t in, std::int64_t out) {
  return torch::nn::ConvTranspose2d(
      torch::nn::ConvTranspose2dOptions(in, out, 4).stride(2).padding(1));
}

}  // namespace

void LatentActionConfig::validate() const {
  auto fail = [](const std::string& what) { throw_invalid_argument("LatentActionModel: " + what); };
  if (channels.empty()) fail("channels must name at least one level");
  for (std::int64_t c : channels) {
    if (c < 1) fail("every entry of channels must be ≥ 1");
  }
  if (image_channels < 1) fail("image_channels must be ≥ 1");
  if (latent_tokens < 1) fail("latent_tokens must be ≥ 1");
  const std::int64_t scale = std::int64_t{1} << channels.size();
  if (image_size < scale || image_size % scale != 0) {
    fail("image_size " + std::to_string(image_size) + " must be a multiple of 2^" +
         std::to_string(channels.size()) + " = " + std::to_string(scale) +
         " (one halving per entry of channels)");
  }
  codebook.validate();
}

LatentActionModelImpl::LatentActionModelImpl(const LatentActionConfig& config) : config_(config) {
  config_.validate();
  const auto& ch = config_.channels;
  const auto levels = static_cast<std::int64_t>(ch.size());
  const std::int64_t code_width = config_.latent_tokens * config_.codebook.code_dim;
  action_convs = register_module("action_convs", torch::nn::ModuleList());
  frame_convs = register_module("frame_convs", torch::nn::ModuleList());
  up_convs = register_module("up_convs", torch::nn::ModuleList());
  films = register_module("films", torch::nn::ModuleList());
  for (std::int64_t i = 0; i < levels; ++i) {
    const std::int64_t in = i == 0 ? config_.image_channels : ch[i - 1];
    action_convs->push_back(lam_down_conv(i == 0 ? 2 * in : in, ch[i]));
    frame_convs->push_back(lam_down_conv(in, ch[i]));
  }
  to_latent = register_module("to_latent", torch::nn::Linear(ch.back(), code_width));
  // Up level j (coarse to fine) reads the features of level j, the current frame's skip features
  // there (except at the coarsest level, whose features are the skip) and the code.
  for (std::int64_t j = levels - 1; j >= 0; --j) {
    const std::int64_t in = ch[j] + (j == levels - 1 ? 0 : ch[j]) + code_width;
    const std::int64_t out = j == 0 ? config_.image_channels : ch[j - 1];
    up_convs->push_back(lam_up_conv(in, out));
    films->push_back(Film(code_width, ch[j]));
  }
  codebook = register_module("codebook", VqCodebook(config_.codebook));
}

void LatentActionModelImpl::check_frames(const torch::Tensor& frames, const char* name) const {
  const std::int64_t s = config_.image_size;
  if (frames.dim() != 4 || frames.size(1) != config_.image_channels || frames.size(2) != s ||
      frames.size(3) != s) {
    throw_invalid_argument(std::string("LatentActionModel: ") + name + " frames must be [B, " +
                           std::to_string(config_.image_channels) + ", " + std::to_string(s) +
                           ", " + std::to_string(s) + "]");
  }
}

torch::Tensor LatentActionModelImpl::encode(const torch::Tensor& current,
                                            const torch::Tensor& future) {
  check_frames(current, "current");
  check_frames(future, "future");
  if (current.size(0) != future.size(0)) {
    throw_invalid_argument("LatentActionModel: current and future hold different batch sizes");
  }
  torch::Tensor x = torch::cat({current, future}, 1);
  for (const auto& conv : *action_convs) x = torch::relu(conv->as<torch::nn::Conv2d>()->forward(x));
  torch::Tensor z = to_latent->forward(x.mean({2, 3}));  // [B, T·D]
  return z.reshape({current.size(0), config_.latent_tokens, config_.codebook.code_dim});
}

torch::Tensor LatentActionModelImpl::decode(const torch::Tensor& current,
                                            const torch::Tensor& codes) {
  check_frames(current, "current");
  const std::int64_t b = current.size(0);
  const std::int64_t width = config_.latent_tokens * config_.codebook.code_dim;
  if (codes.numel() != b * width) {
    throw_invalid_argument("LatentActionModel: codes must be [B, " +
                           std::to_string(config_.latent_tokens) + ", " +
                           std::to_string(config_.codebook.code_dim) + "]");
  }
  torch::Tensor code = codes.reshape({b, width});
  std::vector<torch::Tensor> skips;
  torch::Tensor x = current;
  for (const auto& conv : *frame_convs) {
    x = torch::relu(conv->as<torch::nn::Conv2d>()->forward(x));
    skips.push_back(x);
  }
  const auto levels = static_cast<std::int64_t>(skips.size());
  for (std::int64_t j = levels - 1; j >= 0; --j) {
    const auto& s = skips[j];
    // FiLM lets the code gate features (move this edge, not that one); the broadcast code below
    // adds it as a bias.
    x = films[levels - 1 - j]->as<Film>()->forward(x.flatten(2).transpose(1, 2), code);
    x = x.transpose(1, 2).reshape(s.sizes());
    torch::Tensor grid_code =
        code.view({b, -1, 1, 1}).expand({b, code.size(1), s.size(2), s.size(3)});
    torch::Tensor in =
        j == levels - 1 ? torch::cat({x, grid_code}, 1) : torch::cat({x, s, grid_code}, 1);
    x = up_convs[levels - 1 - j]->as<torch::nn::ConvTranspose2d>()->forward(in);
    if (j > 0) x = torch::relu(x);
  }
  return current + x;  // the decoder predicts the change, so "nothing moved" is its easy start
}

LatentActionOutput LatentActionModelImpl::forward(const torch::Tensor& current,
                                                  const torch::Tensor& future) {
  const std::int64_t b = current.size(0), t = config_.latent_tokens, d = config_.codebook.code_dim;
  torch::Tensor z = encode(current, future);
  VqOutput vq = codebook->forward(z.reshape({b * t, d}));
  LatentActionOutput out;
  out.indices = vq.indices.reshape({b, t});
  out.reconstruction = decode(current, vq.quantized.reshape({b, t, d}));
  out.reconstruction_loss = torch::mse_loss(out.reconstruction, future);
  out.codebook_loss = vq.codebook_loss;
  out.commitment_loss = vq.commitment_loss;
  out.loss = out.reconstruction_loss + out.codebook_loss + out.commitment_loss;
  out.perplexity = vq.perplexity;
  return out;
}

torch::Tensor LatentActionModelImpl::encode_indices(const torch::Tensor& current,
                                                    const torch::Tensor& future) {
  torch::NoGradGuard no_grad;
  const std::int64_t b = current.size(0), t = config_.latent_tokens;
  torch::Tensor z = encode(current, future).reshape({b * t, config_.codebook.code_dim});
  torch::Tensor indices = codebook->nearest(z);
  torch::Tensor counts = torch::bincount(indices, {}, config_.codebook.num_codes);
  codebook->usage_counts().add_(counts.to(torch::kFloat));
  return indices.reshape({b, t});
}

torch::Tensor LatentActionModelImpl::predict(const torch::Tensor& current,
                                             const torch::Tensor& indices) {
  if (indices.dim() != 2 || indices.size(0) != current.size(0) ||
      indices.size(1) != config_.latent_tokens) {
    throw_invalid_argument("LatentActionModel: token indices must be [B, " +
                           std::to_string(config_.latent_tokens) + "]");
  }
  return decode(current, codebook->lookup(indices));
}

}  // namespace vla::nn
