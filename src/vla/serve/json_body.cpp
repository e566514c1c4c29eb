#include "vla/serve/json_body.h"

#include "vla/core/error.h"

namespace vla::serve {

nlohmann::json parse_json_object(const std::string& body,
                                 std::initializer_list<std::string_view> allowed_fields,
                                 bool empty_ok) {
  if (body.find_first_not_of(" \t\r\n") == std::string::npos) {
    if (empty_ok) return nlohmann::json::object();
    throw_invalid_argument("the request body must be a JSON object, got an empty body");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body);
  } catch (const nlohmann::json::parse_error& e) {
    const std::string what = e.what();
    const bool utf8 = what.find("UTF-8") != std::string::npos;
    throw_invalid_argument(std::string("the request body is not valid JSON") +
                           (utf8 ? " (invalid UTF-8 in a string)" : "") + " at byte " +
                           std::to_string(e.byte));
  }
  if (!j.is_object()) throw_invalid_argument("the request body must be a JSON object");
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (std::string_view f : allowed_fields) known = known || key == f;
    if (!known) {
      std::string list;
      for (std::string_view f : allowed_fields) list += (list.empty() ? "" : ", ") + std::string(f);
      throw_invalid_argument("unknown field '" + key +
                             "' (accepted: " + (list.empty() ? "none" : list) + ")");
    }
  }
  return j;
}

std::string string_field(const nlohmann::json& object, std::string_view name,
                         const std::string& fallback) {
  const auto it = object.find(name);
  if (it == object.end() || it->is_null()) return fallback;
  if (!it->is_string())
    throw_invalid_argument("field '" + std::string(name) + "' must be a string");
  return it->get<std::string>();
}

std::uint64_t uint_field(const nlohmann::json& object, std::string_view name,
                         std::uint64_t fallback) {
  const auto it = object.find(name);
  if (it == object.end() || it->is_null()) return fallback;
  if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<std::int64_t>() >= 0)) {
    throw_invalid_argument("field '" + std::string(name) + "' must be a non-negative integer");
  }
  return it->get<std::uint64_t>();
}

}  // namespace vla::serve
