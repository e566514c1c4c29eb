// The module's only torch translation unit: Policy::act behind the torch-free ActionSource.
#include "vla/runtime/policy_source.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "vla/core/error.h"
#include "vla/policy/heads/registry.h"
#include "vla/policy/policy.h"
#include "vla/runtime/family_source.h"

namespace vla::runtime {
namespace {

constexpr int kMinImageSide = 8;
constexpr int kMaxImageSide = 4096;

constexpr std::uintmax_t kMaxCardBytes = 64 * 1024;

// A small text file for the model card; "" when it is missing, unreadable or too large.
std::string card_text(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > kMaxCardBytes) return "";
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Latent-action caching (ActionRequest::cache_latent): the encoded prefix behind the handle.
struct PolicyLatent : LatentHandle {
  explicit PolicyLatent(std::shared_ptr<const policy::HeadContext> c) : context(std::move(c)) {}
  std::shared_ptr<const policy::HeadContext> context;
};

class PolicySource : public ActionSource {
 public:
  PolicySource(std::shared_ptr<const policy::Policy> policy, const std::filesystem::path& dir)
      : policy_(std::move(policy)) {
    const policy::PolicyConfig& c = policy_->config();
    info_.parameters = policy_->parameters().total;
    if (!dir.empty()) {
      info_.readme = card_text(dir / "README.md");
      info_.recipe = card_text(dir.lexically_normal().parent_path().parent_path() / "config.yaml");
    }
    info_.head = c.head;
    info_.json_commands = policy::describe_head(c.head).emits_commands;
    // The JSON head answers one command; its chunk row is the (distance, angle) signature.
    info_.horizon = info_.json_commands ? 1 : static_cast<int>(c.chunk_size);
    info_.action_dim = info_.json_commands ? 2 : static_cast<int>(c.action_dim);
    info_.dt_s = c.control_dt_s;
    info_.cameras = c.cameras;
    info_.image_width = info_.image_height = static_cast<int>(c.image_size);
    info_.state_dim = static_cast<int>(c.state_dim);
  }

  ActionSourceInfo info() const override { return info_; }

  ActionReply infer(const ActionRequest& request) override {
    validate(request.observation);
    const auto t0 = std::chrono::steady_clock::now();
    policy::ThinkingOptions thinking;
    thinking.enabled = request.think;
    // The JSON head's text is its action: nothing to cache between commands.
    const bool cache = request.cache_latent && !info_.json_commands;
    if (cache) thinking.latent_every = 2;  // act() then keeps the prefix it encodes in `state`
    policy::EpisodeState state = policy_->new_episode(request.seed, thinking);
    if (request.think && !request.thought.empty()) {
      state.thought = request.thought;  // the caller's cache: act on it, no new reasoning
      state.thought_call = 0;
    }
    const auto* held = cache ? dynamic_cast<const PolicyLatent*>(request.latent.get()) : nullptr;
    if (held != nullptr) {
      state.latent = held->context;  // the caller's cache: only the action expert runs
      state.latent_call = 0;
    }
    policy::PolicyOutput out = policy_->act(request.observation, state);
    ActionReply reply;
    if (cache && state.latent) {
      // A fresh answer (think) drops the held prefix, and act() encodes a new one.
      reply.latent_fresh = held == nullptr || state.latent != held->context;
      reply.latent =
          reply.latent_fresh ? std::make_shared<const PolicyLatent>(state.latent) : request.latent;
    }
    reply.sequence = request.sequence;
    reply.thought = out.thought;
    reply.thought_fresh = out.thought_fresh;
    reply.dt_s = out.chunk.dt_s;
    reply.command_text = out.command_text;
    const torch::Tensor a = out.chunk.actions.to(torch::kDouble).contiguous();
    const auto h = a.size(0), d = a.size(1);
    const double* p = a.data_ptr<double>();
    reply.actions.assign(static_cast<std::size_t>(h), std::vector<double>(d));
    for (std::int64_t i = 0; i < h; ++i) {
      std::copy(p + i * d, p + (i + 1) * d, reply.actions[static_cast<std::size_t>(i)].begin());
    }
    reply.latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return reply;
  }

 private:
  // Everything Policy::act would trip over, checked up front with messages for API clients.
  void validate(const Observation& obs) const {
    for (const std::string& cam : info_.cameras) {
      auto it = obs.images.find(cam);
      if (it == obs.images.end()) {
        throw_invalid_argument("observation has no image from camera '" + cam +
                               "' (the policy reads " + std::to_string(info_.cameras.size()) +
                               " camera(s))");
      }
      const Image& im = it->second;
      if (im.channels != 3) {
        throw_invalid_argument("image '" + cam + "' must be RGB (3 channels), got " +
                               std::to_string(im.channels));
      }
      if (im.width < kMinImageSide || im.height < kMinImageSide || im.width > kMaxImageSide ||
          im.height > kMaxImageSide) {
        throw_invalid_argument("image '" + cam + "' is " + std::to_string(im.width) + "x" +
                               std::to_string(im.height) + "; each side must be in [" +
                               std::to_string(kMinImageSide) + ", " +
                               std::to_string(kMaxImageSide) + "]");
      }
      if (im.pixels.size() != static_cast<std::size_t>(im.width) * im.height * im.channels) {
        throw_invalid_argument("image '" + cam + "' has " + std::to_string(im.pixels.size()) +
                               " bytes, expected width*height*3");
      }
    }
    if (info_.state_dim > 0) {
      if (static_cast<int>(obs.state.size()) != info_.state_dim) {
        throw_invalid_argument("observation state has " + std::to_string(obs.state.size()) +
                               " values, the policy expects " + std::to_string(info_.state_dim));
      }
      for (double x : obs.state) {
        if (!std::isfinite(x)) throw_invalid_argument("observation state must be finite");
      }
    }
    if (policy_->config().use_instruction) validate_instruction(obs.instruction);
  }

  std::shared_ptr<const policy::Policy> policy_;
  ActionSourceInfo info_;
};

}  // namespace

std::shared_ptr<ActionSource> make_policy_source(std::shared_ptr<const policy::Policy> policy,
                                                 const std::filesystem::path& dir) {
  if (!policy) throw_invalid_argument("make_policy_source: policy is null");
  if (policy->model()->is_training()) {
    throw_invalid_argument("make_policy_source: the policy must be in eval mode (model()->eval())");
  }
  return std::make_shared<PolicySource>(std::move(policy), dir);
}

std::shared_ptr<ActionSource> load_policy_source(const std::filesystem::path& dir,
                                                 const std::filesystem::path& tokenizer,
                                                 const std::string& kernels) {
  if (is_family_checkpoint(dir)) {
    FamilySourceOptions options;
    options.tokenizer = tokenizer;
    options.kernels = kernels;
    return load_family_source(dir, options);
  }
  if (kernels != "off")
    throw_invalid_argument("--kernels " + kernels + ": '" + dir.string() +
                           "' is a libvla policy, whose inference kernels are always on; "
                           "--kernels applies to SmolVLA / Qwen2-VL checkpoints");
  return make_policy_source(policy::Policy::load(dir), dir);
}

}  // namespace vla::runtime
