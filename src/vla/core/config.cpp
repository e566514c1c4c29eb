#include "vla/core/config.h"

#include <algorithm>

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

YAML::Node merge_yaml(const YAML::Node& base, const YAML::Node& over) {
  if (over.IsNull()) return YAML::Clone(base);
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& entry : over) {
    const auto key = entry.first.as<std::string>();
    // A key the base lacks reads back as an invalid node, which must not be asked its type.
    const YAML::Node under = base[key];
    out[key] = under.IsDefined() ? merge_yaml(under, entry.second) : YAML::Clone(entry.second);
  }
  return out;
}

namespace {

constexpr std::size_t kMaxBaseDepth = 16;

YAML::Node load_chain(const std::filesystem::path& path, std::vector<std::string>& chain) {
  const std::string name = std::filesystem::weakly_canonical(path).string();
  auto trail = [&] {
    std::string text;
    for (const auto& link : chain) text += link + " -> ";
    return text + name;
  };
  if (std::find(chain.begin(), chain.end(), name) != chain.end()) {
    throw_bad_config("config 'base:' chain loops: " + trail());
  }
  if (chain.size() >= kMaxBaseDepth) {
    throw_bad_config("config 'base:' chain is deeper than " + std::to_string(kMaxBaseDepth) + ": " +
                     trail());
  }
  if (!chain.empty() && !std::filesystem::exists(path)) {
    throw_bad_config(chain.back() + ": base '" + path.string() + "' does not exist");
  }
  YAML::Node root = load_yaml_file(path);
  if (!root.IsMap() || !root["base"].IsDefined()) return root;
  const YAML::Node base_key = root["base"];
  if (!base_key.IsScalar() || base_key.Scalar().empty()) {
    throw_bad_config(path.string() + ": key 'base': expected a file name, got " +
                     detail::describe(base_key));
  }
  const std::filesystem::path base_path = path.parent_path() / base_key.Scalar();
  chain.push_back(name);
  YAML::Node base = load_chain(base_path, chain);
  chain.pop_back();
  root.remove("base");
  return merge_yaml(base, root);
}

}  // namespace

YAML::Node load_yaml_with_base(const std::filesystem::path& path) {
  std::vector<std::string> chain;
  return load_chain(path, chain);
}

namespace {

// One dotted key segment: a mapping key and the list indices after it ("stages[1]").
struct KeySegment {
  std::string name;
  std::vector<std::size_t> indices;
};

KeySegment parse_segment(std::string part, const std::string& key) {
  KeySegment seg;
  while (!part.empty() && part.back() == ']') {
    const auto open = part.rfind('[');
    if (open == std::string::npos) throw_bad_config("--set " + key + ": unbalanced ']'");
    try {
      seg.indices.insert(seg.indices.begin(),
                         std::stoul(part.substr(open + 1, part.size() - open - 2)));
    } catch (const std::exception&) {
      throw_bad_config("--set " + key + ": '" + part + "' has a bad list index");
    }
    part.resize(open);
  }
  if (part.empty()) throw_bad_config("--set: empty key segment in '" + key + "'");
  seg.name = std::move(part);
  return seg;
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
  // Walks mappings (creating them as needed) and existing list elements to the last key.
  // YAML::Node's operator= writes through to the node it refers to, so moving along the path
  // uses reset().
  YAML::Node node = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const KeySegment seg = parse_segment(parts[i], key);
    const bool last = i + 1 == parts.size();
    if (!node.IsMap() && !node.IsNull()) {
      std::string where;
      for (std::size_t k = 0; k < i; ++k) where += (k ? "." : "") + parts[k];
      throw_bad_config("--set " + key + ": '" + where + "' is not a mapping");
    }
    if (last && seg.indices.empty()) {
      node[seg.name] = value;
      return;
    }
    YAML::Node child = node[seg.name];
    if (seg.indices.empty() && (!child.IsDefined() || child.IsNull())) {
      node[seg.name] = YAML::Node(YAML::NodeType::Map);
      child.reset(node[seg.name]);
    }
    for (std::size_t j = 0; j < seg.indices.size(); ++j) {
      const std::size_t index = seg.indices[j];
      if (!child.IsSequence() || index >= child.size()) {
        throw_bad_config("--set " + key + ": '" + parts[i] + "' has no element [" +
                         std::to_string(index) + "] (the config file must define it)");
      }
      if (last && j + 1 == seg.indices.size()) {
        child[index] = value;
        return;
      }
      const YAML::Node element = child[index];
      child.reset(element);
    }
    node.reset(child);
  }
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
