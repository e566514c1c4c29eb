#include "vla/policy/families/qwen2vl/qwen2vl_policy.h"

#include <limits>

#include "vla/core/error.h"
#include "vla/core/rng.h"
#include "vla/core/rng_torch.h"
#include "vla/policy/families/common/checkpoint_tokenizer.h"
#include "vla/policy/families/qwen2vl/qwen2vl_checkpoint.h"
#include "vla/policy/families/qwen2vl/qwen2vl_kernels.h"
#include "vla/policy/families/qwen2vl/qwen2vl_layout.h"
#include "vla/policy/json_command.h"

namespace vla::policy::qwen2vl {
namespace {

constexpr std::size_t kQwenMaxInstructionBytes = 512;

void qwen_append(std::vector<std::int64_t>& ids, const std::vector<text::TokenId>& more) {
  ids.insert(ids.end(), more.begin(), more.end());
}

}  // namespace

void Qwen2VlPolicyOptions::validate() const {
  if (camera.empty()) throw_invalid_argument("qwen2vl policy: camera must not be empty");
  if (samples < 1 || samples > 64)
    throw_invalid_argument("qwen2vl policy: samples must be in [1, 64]");
  if (samples > 1 && !(temperature > 0.0)) {
    throw_invalid_argument("qwen2vl policy: temperature must be > 0 when samples > 1");
  }
  if (max_new_tokens < 8 || max_new_tokens > 512) {
    throw_invalid_argument("qwen2vl policy: max_new_tokens must be in [8, 512]");
  }
  families::resolve_family_kernels(kernels);  // names the setting when it is not one
}

std::shared_ptr<const Qwen2VlPolicy> Qwen2VlPolicy::load(const std::filesystem::path& dir,
                                                         const std::filesystem::path& tokenizer,
                                                         const Qwen2VlPolicyOptions& options) {
  options.validate();  // before the weights are mapped and packed
  Qwen2VLForConditionalGeneration model = load_model(dir);
  const families::FamilyKernels kernels = families::resolve_family_kernels(options.kernels);
  if (kernels != families::FamilyKernels::kOff) prepare_kernels(*model, kernels);
  auto tok = families::load_checkpoint_tokenizer(
      dir, static_cast<std::size_t>(model->config().vocab_size), tokenizer);
  return std::make_shared<const Qwen2VlPolicy>(model, std::move(tok), options);
}

Qwen2VlPolicy::Qwen2VlPolicy(Qwen2VLForConditionalGeneration model,
                             std::shared_ptr<const text::Tokenizer> tokenizer,
                             Qwen2VlPolicyOptions options)
    : model_(std::move(model)), tokenizer_(std::move(tokenizer)), options_(std::move(options)) {
  options_.validate();
  if (!tokenizer_) throw_invalid_argument("Qwen2VlPolicy: tokenizer is null");
  model_->eval();
  mask_ = std::make_shared<const TokenMask>(grammar_, *tokenizer_);
  const auto states = static_cast<std::int64_t>(grammar_.num_states());
  const auto vocab = static_cast<std::int64_t>(mask_->vocab_size());
  // A copy: from_blob only views the mask's table.
  torch::Tensor table = torch::from_blob(const_cast<std::int16_t*>(mask_->table().data()),
                                         {states, vocab}, torch::kShort);
  allowed_ = table.ge(0).clone();
}

std::int64_t Qwen2VlPolicy::parameter_count() const {
  return qwen2vl::parameter_count(config());
}

void Qwen2VlPolicy::validate(const Observation& obs) const {
  auto it = obs.images.find(options_.camera);
  if (it == obs.images.end()) {
    throw_invalid_argument("observation has no image from camera '" + options_.camera +
                           "' (the Qwen2-VL policy reads one camera)");
  }
  const Image& im = it->second;
  if (im.channels != 3) {
    throw_invalid_argument("image '" + options_.camera + "' must be RGB (3 channels), got " +
                           std::to_string(im.channels));
  }
  if (im.width < 10 || im.height < 10 || im.width > 4096 || im.height > 4096) {
    throw_invalid_argument("image '" + options_.camera + "' is " + std::to_string(im.width) + "x" +
                           std::to_string(im.height) + "; each side must be in [10, 4096]");
  }
  if (im.pixels.size() != static_cast<std::size_t>(im.width) * im.height * 3) {
    throw_invalid_argument("image '" + options_.camera + "' has " +
                           std::to_string(im.pixels.size()) + " bytes, expected width*height*3");
  }
  if (obs.instruction.empty()) throw_invalid_argument("observation instruction is empty");
  if (obs.instruction.size() > kQwenMaxInstructionBytes) {
    throw_invalid_argument("observation instruction is longer than 512 bytes");
  }
}

std::vector<std::int64_t> Qwen2VlPolicy::prompt_ids(const std::string& instruction,
                                                    const GridThw& grid) const {
  const Config& c = config();
  const std::int64_t image_tokens = merged_token_count(grid, c.vision_config.spatial_merge_size);
  const auto im_start = tokenizer_->token_to_id("<|im_start|>");
  const auto im_end = tokenizer_->token_to_id("<|im_end|>");
  const bool chat = im_start.has_value() && im_end.has_value();
  std::vector<std::int64_t> ids;
  auto text = [&](const std::string& s) { qwen_append(ids, tokenizer_->encode(s, false)); };
  if (chat) {  // Qwen2-VL's chat template, one user turn, the assistant's turn opened
    ids.push_back(*im_start);
    text("system\nYou are a helpful assistant.");
    ids.push_back(*im_end);
    text("\n");
    ids.push_back(*im_start);
    text("user\n");
  }
  ids.push_back(c.vision_start_token_id);
  ids.insert(ids.end(), static_cast<std::size_t>(image_tokens), c.image_token_id);
  ids.push_back(c.vision_end_token_id);
  text(instruction);
  if (chat) {
    ids.push_back(*im_end);
    text("\n");
    ids.push_back(*im_start);
    text("assistant\n");
  }
  return ids;
}

std::string Qwen2VlPolicy::decode(const torch::Tensor& ids, const ImageBatch& images,
                                  c10::optional<at::Generator> generator) const {
  const auto n = allowed_.size(1);  // ids the tokenizer spells (<= the model's vocab)
  DecodeState state;
  torch::Tensor logits =
      model_.ptr()->forward(ids, &images, &state, /*last_only=*/true).select(1, -1)[0];
  std::vector<text::TokenId> out;
  int st = grammar_.start();
  for (int step = 0; step < options_.max_new_tokens; ++step) {
    torch::Tensor scores = logits.narrow(0, 0, n).masked_fill(
        allowed_[st].logical_not(), -std::numeric_limits<float>::infinity());
    std::int64_t tok = 0;
    if (generator.has_value()) {
      torch::Tensor p = torch::softmax(scores / options_.temperature, 0);
      tok = torch::multinomial(p, 1, false, generator).item<std::int64_t>();
    } else {
      tok = scores.argmax().item<std::int64_t>();
    }
    const int next = mask_->next(st, static_cast<text::TokenId>(tok));
    if (next == CommandGrammar::kReject) {
      throw Error(ErrorCategory::kInternal,
                  "qwen2vl: the grammar mask let a rejected token through");
    }
    out.push_back(static_cast<text::TokenId>(tok));
    if (grammar_.accepting(next)) return tokenizer_->decode(out);
    st = next;
    torch::Tensor next_id = torch::full({1, 1}, tok, torch::kLong);
    logits = model_.ptr()->forward(next_id, nullptr, &state).select(1, -1)[0];
  }
  throw Error(ErrorCategory::kInternal, "qwen2vl: no complete command within max_new_tokens = " +
                                            std::to_string(options_.max_new_tokens));
}

Qwen2VlCommand Qwen2VlPolicy::act(const Observation& obs, std::uint64_t seed) const {
  validate(obs);
  torch::NoGradGuard no_grad;
  const Image& im = obs.images.at(options_.camera);
  torch::Tensor hwc = torch::from_blob(const_cast<std::uint8_t*>(im.pixels.data()),
                                       {im.height, im.width, 3}, torch::kUInt8)
                          .clone();
  ImagePatches patches = preprocess_image(hwc, config().vision_config, options_.image);
  ImageBatch images{patches.pixel_values, {patches.grid}};
  const std::vector<std::int64_t> prompt = prompt_ids(obs.instruction, patches.grid);
  torch::Tensor ids = torch::tensor(prompt, torch::kLong).view({1, -1});
  Qwen2VlCommand result;
  std::vector<std::optional<JsonCommand>> parsed;
  for (int s = 0; s < options_.samples; ++s) {
    c10::optional<at::Generator> gen;
    if (options_.samples > 1)
      gen = make_torch_generator(mix_seed(seed, static_cast<std::uint64_t>(s)));
    result.samples.push_back(decode(ids, images, gen));
    parsed.push_back(parse_json_command(result.samples.back()).command);
  }
  const auto best = majority_vote(parsed);
  if (!best) throw Error(ErrorCategory::kInternal, "qwen2vl: constrained decoding gave no command");
  result.text = result.samples[*best];
  result.command = *parsed[*best];
  std::tie(result.distance_m, result.angle_rad) = result.command.signature();
  return result;
}

}  // namespace vla::policy::qwen2vl
