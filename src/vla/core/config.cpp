#include "vla/core/config.h"

#include "vla/core/file_io.h"

namespace vla::config {

YAML::Node parse_yaml(const std::string& text, const std::string& source_name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw_bad_config("'" + source_name + "' is not valid YAML: line " +
                     std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

YAML::Node load_yaml_file(const std::filesystem::path& path) {
  return parse_yaml(read_file(path), path.string());
}

namespace {

// Walks (creating maps as needed) to the parent of the last key and assigns the value there.
void set_path(YAML::Node node, const std::vector<std::string>& parts, std::size_t index,
              const YAML::Node& value, const std::string& full_key) {
  if (!node.IsMap() && !node.IsNull()) {
    std::string where;
    for (std::size_t i = 0; i < index; ++i) where += (i ? "." : "") + parts[i];
    throw_bad_config("--set " + full_key + ": '" + where + "' is not a mapping");
  }
  if (index + 1 == parts.size()) {
    node[parts[index]] = value;
    return;
  }
  YAML::Node child = node[parts[index]];
  if (!child.IsDefined() || child.IsNull()) {
    node[parts[index]] = YAML::Node(YAML::NodeType::Map);
    child = node[parts[index]];
  }
  set_path(child, parts, index + 1, value, full_key);
}

}  // namespace

void apply_override(YAML::Node& root, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw_bad_config("--set expects key=value (e.g. train.lr=1e-4), got '" +
                     std::string(assignment) + "'");
  }
  const std::string key(assignment.substr(0, eq));
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (parts.back().empty()) throw_bad_config("--set: empty key segment in '" + key + "'");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  const YAML::Node value = parse_yaml(std::string(assignment.substr(eq + 1)), "--set " + key);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  set_path(root, parts, 0, value, key);
}

namespace detail {

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

void type_error(const std::string& key, const std::string& source, const char* expected,
                const YAML::Node& node) {
  throw_bad_config(source + ": key '" + key + "': expected " + expected + ", got " +
                   describe(node));
}

std::string join_key(const std::string& prefix, std::string_view name) {
  return prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
}

void Reader::reject_unknown() const {
  for (const auto& entry : node_) {
    const auto name = entry.first.as<std::string>();
    if (known_.count(name)) continue;
    std::string known_list;
    for (const auto& k : known_) known_list += (known_list.empty() ? "" : ", ") + k;
    throw_bad_config(source_ + ": unknown key '" + join_key(prefix_, name) + "' (known keys" +
                     (prefix_.empty() ? "" : " of '" + prefix_ + "'") + ": " + known_list + ")");
  }
}

}  // namespace detail
}  // namespace vla::config
