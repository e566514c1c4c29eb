#include "vla/train/rl/rl_recipe.h"

#include "vla/core/config.h"
#include "vla/core/error.h"

namespace vla::train::rl {

void RlSection::validate() const {
  if (world.empty()) throw_bad_config("rl.world is required (e.g. loco)");
  if (task.empty()) throw_bad_config("rl.task is required (e.g. lmo)");
  if (num_envs < 1) throw_bad_config("rl.num_envs must be at least 1");
  if (env_threads < 1) throw_bad_config("rl.env_threads must be at least 1");
  if (eval_episodes < 0) throw_bad_config("rl.eval_episodes must not be negative");
}

bool is_rl_recipe(const std::filesystem::path& path) {
  const YAML::Node root = config::load_yaml_with_base(path);
  return root.IsMap() && root["rl"].IsDefined();
}

RlRecipe load_rl_recipe(const std::filesystem::path& path,
                        const std::vector<std::string>& overrides) {
  YAML::Node root = config::load_yaml_with_base(path);
  for (const auto& assignment : overrides) config::apply_override(root, assignment);
  const std::string source = path.string();
  if (!root.IsMap() || !root["rl"].IsDefined()) {
    throw_bad_config(source + ": an RL recipe needs an `rl:` section (world, task, ...)");
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "rl" && key != "ppo" && key != "out" && key != "base") {
      throw_bad_config(source + ": unknown key '" + key + "' (an RL recipe has out, rl, ppo)");
    }
  }
  RlRecipe r;
  if (root["out"].IsDefined()) r.out = root["out"].as<std::string>();
  config::detail::read_struct(root["rl"], r.rl, "rl", source);
  r.ppo = ppo_config_from_yaml(root, source);
  return r;
}

}  // namespace vla::train::rl
