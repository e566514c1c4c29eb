// JSON for visit() configs: the same field list that binds YAML (config.h) writes and reads JSON,
// so a config saved inside a checkpoint (config.json) and the YAML a user edits never drift apart.
//
//   nlohmann::json j = vla::config::to_json(policy_config);
//   auto c = vla::config::from_json<PolicyConfig>(j, "run/config.json");
//
// Reading goes through the YAML binder, so a bad config.json gets the same errors as a bad YAML
// file: unknown keys, wrong types and out-of-range integers name the full key and the source.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vla/core/config.h"

namespace vla::config {

namespace detail {

// JSON value → YAML node (scalars keep their JSON spelling, which YAML reads back the same).
YAML::Node json_to_yaml(const nlohmann::json& value);

class JsonWriter {
 public:
  template <class T>
  void operator()(std::string_view name, const T& field) {
    json[std::string(name)] = to_value(field);
  }
  template <class T>
  static nlohmann::json to_value(const T& value) {
    if constexpr (std::is_same_v<T, bool> || std::is_arithmetic_v<T> ||
                  std::is_same_v<T, std::string>) {
      return nlohmann::json(value);
    } else if constexpr (IsVector<T>::value) {
      nlohmann::json array = nlohmann::json::array();
      for (const auto& item : value) array.push_back(to_value(item));
      return array;
    } else if constexpr (IsStringMap<T>::value) {
      nlohmann::json object = nlohmann::json::object();
      for (const auto& [k, v] : value) object[k] = to_value(v);
      return object;
    } else {
      JsonWriter inner;
      const_cast<T&>(value).visit(inner);  // visit() is written once, for both directions
      return inner.json;
    }
  }
  nlohmann::json json = nlohmann::json::object();
};

}  // namespace detail

template <class T>
nlohmann::json to_json(const T& config) {
  return detail::JsonWriter::to_value(config);
}

// Binds a JSON object onto a default-constructed T (then T::validate()).
template <class T>
T from_json(const nlohmann::json& value, const std::string& source_name) {
  return from_yaml<T>(detail::json_to_yaml(value), source_name);
}

}  // namespace vla::config
