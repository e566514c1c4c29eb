// Configs: plain structs with defaults, bound to YAML files and `--set a.b.c=value` overrides.
//
// A config struct lists its fields once, in a visit() member; binding, validation messages and
// the dump of the effective config all come from that one list:
//
//   struct OptimConfig {
//     double lr = 2e-4;
//     int warmup_steps = 10;
//     template <class V> void visit(V& v) { v("lr", lr); v("warmup_steps", warmup_steps); }
//     void validate() const { if (lr <= 0) vla::throw_bad_config("optim.lr must be > 0"); }
//   };
//   auto cfg = vla::config::load<TrainConfig>("configs/nav_flow.yaml", {"optim.lr=1e-3"});
//
// Unknown keys, wrong types and out-of-range integers are vla::Error (kBadConfig) naming the full
// key ("optim.lr") and the source file. yaml-cpp was chosen: Debian-packaged, full YAML 1.2, and
// the de-facto C++ YAML library.
#pragma once

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "vla/core/error.h"

namespace vla::config {

// Parses YAML text (or a file); errors name the source and line.
YAML::Node parse_yaml(const std::string& text, const std::string& source_name);
YAML::Node load_yaml_file(const std::filesystem::path& path);

// A file with a top-level `base: other.yaml` (relative to the file's folder) starts from that
// file and overrides it: mappings merge key by key, anything else (a number, a list such as
// `stages`) replaces the base's value. Bases may chain; a cycle or a missing base names the
// chain. Why: recipes that differ in a few keys (a DAgger round of configs/nav_flow.yaml) state
// only those keys, so a change to the base reaches every round.
YAML::Node load_yaml_with_base(const std::filesystem::path& path);
// `over` laid onto `base` by the rule above (neither argument is modified).
YAML::Node merge_yaml(const YAML::Node& base, const YAML::Node& over);

// Applies "a.b.c=value" to `root` (value parsed as YAML: 3, 2e-4, true, [1, 2], text).
// A segment may index a list the file already defines: "stages[1].lora.rank=8".
void apply_override(YAML::Node& root, std::string_view assignment);

namespace detail {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsStringMap : std::false_type {};
template <class T>
struct IsStringMap<std::map<std::string, T>> : std::true_type {};

[[noreturn]] void type_error(const std::string& key, const std::string& source,
                             const char* expected, const YAML::Node& node);
std::string describe(const YAML::Node& node);
std::string join_key(const std::string& prefix, std::string_view name);

class Reader;
template <class T>
void read_value(const YAML::Node& node, T& out, const std::string& key, const std::string& source);

// Walks a struct's visit() list, reading each present key and rejecting unknown ones.
class Reader {
 public:
  Reader(const YAML::Node& node, std::string prefix, std::string source)
      : node_(node), prefix_(std::move(prefix)), source_(std::move(source)) {}

  template <class T>
  void operator()(std::string_view name, T& field) {
    known_.emplace(name);
    const YAML::Node child = node_[std::string(name)];
    if (!child.IsDefined() || child.IsNull()) return;  // keep the default
    read_value(child, field, join_key(prefix_, name), source_);
  }

  // Throws on keys the struct does not know, listing the ones it does.
  void reject_unknown() const;

 private:
  const YAML::Node& node_;
  std::string prefix_;
  std::string source_;
  std::set<std::string, std::less<>> known_;
};

template <class T>
void read_struct(const YAML::Node& node, T& out, const std::string& key,
                 const std::string& source) {
  if (!node.IsMap()) type_error(key.empty() ? "<root>" : key, source, "a mapping", node);
  Reader reader(node, key, source);
  out.visit(reader);
  reader.reject_unknown();
  if constexpr (requires { out.validate(); }) out.validate();
}

template <class T>
void read_value(const YAML::Node& node, T& out, const std::string& key, const std::string& source) {
  if constexpr (std::is_same_v<T, bool>) {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      type_error(key, source, "true or false", node);
    }
    out = value;
  } else if constexpr (std::is_integral_v<T>) {
    if (!node.IsScalar()) type_error(key, source, "an integer", node);
    const std::string& text = node.Scalar();
    long long value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) {
      type_error(key, source, "an integer", node);
    }
    if (value < static_cast<long long>(std::numeric_limits<T>::min()) ||
        static_cast<unsigned long long>(value) >
            static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
      type_error(key, source, "an integer in range", node);
    }
    out = static_cast<T>(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    double value = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) {
      type_error(key, source, "a number", node);
    }
    out = static_cast<T>(value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!node.IsScalar()) type_error(key, source, "a string", node);
    out = node.Scalar();
  } else if constexpr (IsVector<T>::value) {
    if (!node.IsSequence()) type_error(key, source, "a list", node);
    T values(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) {
      read_value(node[i], values[i], key + "[" + std::to_string(i) + "]", source);
    }
    out = std::move(values);
  } else if constexpr (IsStringMap<T>::value) {
    if (!node.IsMap()) type_error(key, source, "a mapping", node);
    T values;
    for (const auto& entry : node) {
      const auto name = entry.first.as<std::string>();
      read_value(entry.second, values[name], join_key(key, name), source);
    }
    out = std::move(values);
  } else {
    read_struct(node, out, key, source);
  }
}

// Builds a YAML node from a struct's visit() list: the effective config, defaults included.
class Writer {
 public:
  template <class T>
  void operator()(std::string_view name, const T& field) {
    node[std::string(name)] = to_node(field);
  }
  template <class T>
  static YAML::Node to_node(const T& value) {
    if constexpr (std::is_same_v<T, bool> || std::is_arithmetic_v<T> ||
                  std::is_same_v<T, std::string>) {
      return YAML::Node(value);
    } else if constexpr (IsVector<T>::value) {
      YAML::Node seq(YAML::NodeType::Sequence);
      for (const auto& item : value) seq.push_back(to_node(item));
      return seq;
    } else if constexpr (IsStringMap<T>::value) {
      YAML::Node map(YAML::NodeType::Map);
      for (const auto& [k, v] : value) map[k] = to_node(v);
      return map;
    } else {
      Writer inner;
      inner.node = YAML::Node(YAML::NodeType::Map);
      const_cast<T&>(value).visit(inner);  // visit() is written once, for both directions
      return inner.node;
    }
  }
  YAML::Node node{YAML::NodeType::Map};
};

}  // namespace detail

// Binds a YAML tree onto a default-constructed T, then T::validate() if it has one.
template <class T>
T from_yaml(const YAML::Node& root, const std::string& source_name) {
  T out{};
  if (!root.IsDefined() || root.IsNull()) {
    if constexpr (requires { out.validate(); }) out.validate();
    return out;
  }
  detail::read_struct(root, out, "", source_name);
  return out;
}

// File (may be empty: defaults only; may name a `base:`) + overrides → validated config.
template <class T>
T load(const std::filesystem::path& path, const std::vector<std::string>& overrides = {}) {
  YAML::Node root = path.empty() ? YAML::Node(YAML::NodeType::Map) : load_yaml_with_base(path);
  for (const auto& assignment : overrides) apply_override(root, assignment);
  return from_yaml<T>(root, path.empty() ? std::string("<defaults>") : path.string());
}

// The effective config as a YAML node / text (saved next to checkpoints and datasets).
template <class T>
YAML::Node to_yaml(const T& config) {
  return detail::Writer::to_node(config);
}
template <class T>
std::string dump(const T& config) {
  YAML::Emitter out;
  out << to_yaml(config);
  return std::string(out.c_str()) + "\n";
}

}  // namespace vla::config
