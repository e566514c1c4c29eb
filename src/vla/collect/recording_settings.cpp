#include "vla/collect/recording_settings.h"

#include <string>
#include <vector>

#include "vla/core/error.h"

namespace vla::collect {
namespace {

std::string shown(const nlohmann::json* value) {
  return value ? value->dump() : "(absent)";
}

// Appends "key = stored (this run: wanted)" for every leaf where the two differ.
void collect(const std::string& prefix, const nlohmann::json* stored, const nlohmann::json* wanted,
             std::vector<std::string>& out) {
  const bool objects = stored && wanted && stored->is_object() && wanted->is_object();
  if (!objects) {
    if (!stored || !wanted || *stored != *wanted) {
      out.push_back(prefix + " = " + shown(stored) + " (this run: " + shown(wanted) + ")");
    }
    return;
  }
  auto child = [](const nlohmann::json* object, const std::string& key) -> const nlohmann::json* {
    const auto it = object->find(key);
    return it == object->end() ? nullptr : &*it;
  };
  for (const auto& [key, value] : stored->items()) {  // sorted: the message order is stable
    collect(prefix.empty() ? key : prefix + "." + key, &value, child(wanted, key), out);
  }
  for (const auto& [key, value] : wanted->items()) {
    if (!stored->contains(key))
      collect(prefix.empty() ? key : prefix + "." + key, nullptr, &value, out);
  }
}

}  // namespace

void check_same_settings(const std::filesystem::path& dir, nlohmann::json stored,
                         const nlohmann::json& wanted, const nlohmann::json& absent) {
  if (!stored.is_object()) {
    throw_bad_file(dir.string() + ": the stored recording settings are not a JSON object");
  }
  for (const auto& [key, value] : absent.items()) {
    if (!stored.contains(key)) stored[key] = value;
  }
  std::vector<std::string> differ;
  collect("", &stored, &wanted, differ);
  if (differ.empty()) return;
  std::string list;
  for (const auto& d : differ) list += (list.empty() ? "" : ", ") + d;
  throw_bad_config(dir.string() + " was recorded with other settings: " + list +
                   "; use another --out, or the settings it was recorded with");
}

}  // namespace vla::collect
