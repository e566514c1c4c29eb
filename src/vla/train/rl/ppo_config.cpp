#include "vla/train/rl/ppo_config.h"

#include "vla/core/config.h"
#include "vla/core/error.h"

namespace vla::train::rl {
namespace {

// The recipe as the binder sees it: only `ppo` is read, so its unknown keys are refused with
// the full name ("ppo.lrr") while the recipe's other sections stay the caller's business.
struct PpoSection {
  PpoConfig ppo;
  template <class V>
  void visit(V& v) {
    v("ppo", ppo);
  }
};

void require(bool ok, const std::string& message) {
  if (!ok) throw_bad_config("ppo." + message);
}

void validate_layers(const std::vector<int>& hidden, const char* key) {
  for (int width : hidden) {
    require(width > 0, std::string(key) + " widths must be > 0");
  }
}

}  // namespace

void PpoConfig::validate() const {
  require(total_steps >= 0, "total_steps must be >= 0");
  require(steps_per_env > 0, "steps_per_env must be > 0");
  require(gamma > 0 && gamma <= 1, "gamma must be in (0, 1]");
  require(lam >= 0 && lam <= 1, "lam must be in [0, 1]");
  require(epochs > 0, "epochs must be > 0");
  require(minibatches > 0, "minibatches must be > 0");
  require(clip_ratio > 0, "clip_ratio must be > 0");
  require(value_loss_coef >= 0, "value_loss_coef must be >= 0");
  require(entropy_coef >= 0, "entropy_coef must be >= 0");
  require(max_grad_norm >= 0, "max_grad_norm must be >= 0 (0 = no clipping)");
  require(lr > 0, "lr must be > 0");
  require(lr_schedule == "adaptive" || lr_schedule == "fixed",
          "lr_schedule must be \"adaptive\" or \"fixed\", not \"" + lr_schedule + "\"");
  require(desired_kl > 0, "desired_kl must be > 0");
  require(lr_min > 0 && lr_min <= lr_max, "lr_min must be > 0 and <= lr_max");
  validate_layers(actor_hidden, "actor_hidden");
  validate_layers(critic_hidden, "critic_hidden");
  require(init_noise_std > 0, "init_noise_std must be > 0");
  require(obs_clip > 0, "obs_clip must be > 0");
  for (std::size_t i = 0; i < curriculum.size(); ++i) {
    const std::string at = "curriculum[" + std::to_string(i) + "]";
    require(curriculum[i].phase >= 1, at + ".phase must be >= 1");
    require(curriculum[i].start_step >= 0, at + ".start_step must be >= 0");
    require(i == 0 || curriculum[i].start_step > curriculum[i - 1].start_step,
            at + ".start_step must be larger than the entry before it");
  }
  require(threads > 0, "threads must be > 0");
  require(checkpoint_every > 0, "checkpoint_every must be > 0");
  require(keep_checkpoints > 0, "keep_checkpoints must be > 0");
  require(episode_window > 0, "episode_window must be > 0");
}

int PpoConfig::phase_at(std::int64_t step) const {
  int phase = 1;
  for (const PhaseStart& entry : curriculum) {
    if (entry.start_step <= step) phase = entry.phase;
  }
  return phase;
}

PpoConfig ppo_config_from_yaml(const YAML::Node& root, const std::string& source) {
  YAML::Node section(YAML::NodeType::Map);
  if (root.IsDefined() && root.IsMap() && root["ppo"]) section["ppo"] = root["ppo"];
  return config::from_yaml<PpoSection>(section, source).ppo;
}

PpoConfig load_ppo_config(const std::filesystem::path& path,
                          const std::vector<std::string>& overrides) {
  YAML::Node root = config::load_yaml_with_base(path);
  for (const auto& assignment : overrides) config::apply_override(root, assignment);
  return ppo_config_from_yaml(root, path.string());
}

}  // namespace vla::train::rl
