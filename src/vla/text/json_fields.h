// Checked access to the fields of a tokenizer.json, so that a malformed file fails with a
// vla::Error (kBadFile) naming the file and the field ("model.merges[17]") instead of a
// nlohmann type error. Internal to vla::text.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace vla::text::json_fields {

using nlohmann::json;

// Where a field sits, for messages: the source (file name) and the dotted path inside it.
struct Where {
  std::string source;
  std::string path;
  Where field(std::string_view key) const;
  Where index(std::size_t i) const;
  std::string describe() const;  // "tokenizer.json: field 'model.vocab'"
};

[[noreturn]] void fail(const Where& where, std::string_view problem);

const json& require(const json& object, std::string_view key, const Where& where);
// The field, or nullptr when it is absent or null.
const json* optional(const json& object, std::string_view key);

const json& require_object(const json& value, const Where& where);
const json& require_array(const json& value, const Where& where);
std::string require_string(const json& value, const Where& where);
bool require_bool(const json& value, const Where& where);
long long require_integer(const json& value, const Where& where);

// Convenience for optional scalars with a default.
std::string string_or(const json& object, std::string_view key, std::string_view fallback,
                      const Where& where);
bool bool_or(const json& object, std::string_view key, bool fallback, const Where& where);

}  // namespace vla::text::json_fields
