#include "vla/core/config_json.h"

namespace vla::config::detail {

YAML::Node json_to_yaml(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::object: {
      YAML::Node map(YAML::NodeType::Map);
      for (const auto& [key, item] : value.items()) map[key] = json_to_yaml(item);
      return map;
    }
    case nlohmann::json::value_t::array: {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (const auto& item : value) seq.push_back(json_to_yaml(item));
      return seq;
    }
    case nlohmann::json::value_t::null:
      return YAML::Node(YAML::NodeType::Null);
    case nlohmann::json::value_t::string:
      return YAML::Node(value.get<std::string>());
    default:
      // Numbers and booleans: JSON's spelling is also YAML's (1e-05, true, 42).
      return YAML::Node(value.dump());
  }
}

}  // namespace vla::config::detail
