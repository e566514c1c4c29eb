#include "vla/sim/env_settings.h"

#include <cmath>

#include "vla/core/error.h"

namespace vla::sim {

void apply_env_settings(const std::string& world, const std::map<std::string, double>& settings,
                        const std::vector<EnvSetting>& known) {
  for (const auto& [name, value] : settings) {
    const EnvSetting* slot = nullptr;
    for (const auto& k : known) {
      if (name == k.name) slot = &k;
    }
    if (!slot) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + std::string(k.name);
      throw_invalid_argument("the " + world + " world has no env setting '" + name +
                             "'; known: " + (names.empty() ? "none" : names));
    }
    if (slot->whole) {
      if (!(std::abs(value) < 1e9) || value != std::round(value)) {
        throw_invalid_argument("the " + world + " world's env setting '" + name +
                               "' must be a whole number, got " + std::to_string(value));
      }
      *slot->whole = static_cast<int>(value);
    } else {
      *slot->real = value;
    }
  }
}

}  // namespace vla::sim
