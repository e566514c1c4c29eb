// EnvOptions::settings applied onto a world's config: each world names the settings it takes
// and where they go; a name it does not take, or a fraction for a whole-number setting, is
// refused naming it and listing the known names.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace vla::sim {

struct EnvSetting {
  const char* name;
  double* real = nullptr;  // exactly one of real / whole is set
  int* whole = nullptr;
};

// Throws vla::Error (invalid argument) as above; `world` names the world in the message.
void apply_env_settings(const std::string& world, const std::map<std::string, double>& settings,
                        const std::vector<EnvSetting>& known);

}  // namespace vla::sim
