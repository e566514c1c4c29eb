#include "vla/text/json_fields.h"

#include "vla/core/error.h"

namespace vla::text::json_fields {

Where Where::field(std::string_view key) const {
  return {source, path.empty() ? std::string(key) : path + "." + std::string(key)};
}

Where Where::index(std::size_t i) const {
  return {source, path + "[" + std::to_string(i) + "]"};
}

std::string Where::describe() const {
  return source + ": field '" + (path.empty() ? std::string("<root>") : path) + "'";
}

void fail(const Where& where, std::string_view problem) {
  throw_bad_file(where.describe() + " " + std::string(problem));
}

const json& require(const json& object, std::string_view key, const Where& where) {
  const Where at = where.field(key);
  if (!object.is_object()) fail(where, "must be an object");
  const auto it = object.find(key);
  if (it == object.end()) fail(at, "is missing");
  return *it;
}

const json* optional(const json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return nullptr;
  return &*it;
}

const json& require_object(const json& value, const Where& where) {
  if (!value.is_object()) fail(where, "must be an object");
  return value;
}

const json& require_array(const json& value, const Where& where) {
  if (!value.is_array()) fail(where, "must be an array");
  return value;
}

std::string require_string(const json& value, const Where& where) {
  if (!value.is_string()) fail(where, "must be a string");
  return value.get<std::string>();
}

bool require_bool(const json& value, const Where& where) {
  if (!value.is_boolean()) fail(where, "must be true or false");
  return value.get<bool>();
}

long long require_integer(const json& value, const Where& where) {
  if (!value.is_number_integer()) fail(where, "must be an integer");
  return value.get<long long>();
}

std::string string_or(const json& object, std::string_view key, std::string_view fallback,
                      const Where& where) {
  const json* value = optional(object, key);
  return value ? require_string(*value, where.field(key)) : std::string(fallback);
}

bool bool_or(const json& object, std::string_view key, bool fallback, const Where& where) {
  const json* value = optional(object, key);
  return value ? require_bool(*value, where.field(key)) : fallback;
}

}  // namespace vla::text::json_fields
