#include "vla/policy/normalization_file.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "vla/core/error.h"
#include "vla/core/file_io.h"

namespace vla::policy {
namespace {

std::string number_text(double x) {
  std::ostringstream s;
  s.precision(9);  // enough to tell any two floats apart
  s << x;
  return s.str();
}

}  // namespace

void check_normalization_file(
    const std::filesystem::path& file,
    const std::vector<std::pair<std::string, const NormalizerImpl*>>& normalizers) {
  const std::string where = file.string();
  const std::string fix =
      " (the file repeats model.safetensors' normalizer statistics; "
      "Policy::save writes both, neither is edited by hand)";
  if (!std::filesystem::is_regular_file(file)) throw_bad_file(where + " is missing" + fix);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw_bad_file(where + ": " + e.what());
  }
  if (!j.is_object()) throw_bad_file(where + " must hold a JSON object" + fix);
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const auto& [name, n] : normalizers) known = known || name == key;
    if (!known) {
      throw_bad_file(where + ": '" + key + "' is not a normalizer of this model" + fix);
    }
  }
  for (const auto& [name, n] : normalizers) {
    const auto entry = j.find(name);
    if (entry == j.end() || !entry->is_object()) {
      throw_bad_file(where + ": '" + name + "' is missing" + fix);
    }
    const auto mode = entry->find("mode");
    if (mode == entry->end() || !mode->is_string() ||
        mode->get<std::string>() != to_string(n->mode())) {
      throw_bad_file(where + ": " + name + ".mode is " +
                     (mode == entry->end() ? "missing" : mode->dump()) +
                     ", the model normalizes with \"" + to_string(n->mode()) + "\"" + fix);
    }
    for (const auto& [stat, buffer] :
         {std::pair{"mean", n->mean}, std::pair{"std", n->std}, std::pair{"min", n->min},
          std::pair{"max", n->max}, std::pair{"q01", n->q01}, std::pair{"q99", n->q99}}) {
      const std::string field = name + "." + stat;
      const torch::Tensor have = buffer.to(torch::kDouble).contiguous();
      const auto values = entry->find(stat);
      if (values == entry->end() || !values->is_array() ||
          static_cast<std::int64_t>(values->size()) != have.numel()) {
        throw_bad_file(where + ": " + field + " must be an array of " +
                       std::to_string(have.numel()) + " numbers" + fix);
      }
      const double* h = have.data_ptr<double>();
      for (std::int64_t i = 0; i < have.numel(); ++i) {
        const auto& v = (*values)[static_cast<std::size_t>(i)];
        if (!v.is_number()) {
          throw_bad_file(where + ": " + field + "[" + std::to_string(i) + "] is not a number" +
                         fix);
        }
        // Written from the buffer's own values, so it reads back exactly in the buffer's dtype.
        const double written =
            torch::tensor(v.get<double>(), torch::kDouble).to(buffer.scalar_type()).item<double>();
        if (written != h[i]) {
          throw_bad_file(where + ": " + field + "[" + std::to_string(i) + "] is " +
                         number_text(v.get<double>()) + ", model.safetensors holds " +
                         number_text(h[i]) + fix);
        }
      }
    }
  }
}

}  // namespace vla::policy
