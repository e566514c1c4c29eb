#include "vla/serve/json_body.h"

#include <vector>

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
  // The object keys around the parser's position, so that an out-of-range number names its field.
  std::vector<std::string> keys;
  const nlohmann::json::parser_callback_t track = [&keys](int, nlohmann::json::parse_event_t event,
                                                          nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty()) keys.back() = parsed.get<std::string>();
    return true;
  };
  try {
    j = nlohmann::json::parse(body, track);
  } catch (const nlohmann::json::out_of_range& e) {
    // nlohmann refuses a number beyond double's range (1e999) as out_of_range, not parse_error.
    std::string field;
    for (const auto& k : keys) {
      if (!k.empty()) field += (field.empty() ? "" : ".") + k;
    }
    const std::string what = e.what();
    const auto quote = what.find('\'');
    const std::string number = quote == std::string::npos ? "" : " " + what.substr(quote);
    throw_invalid_argument(
        (field.empty() ? std::string("the request body") : "field '" + field + "'") +
        " holds a number" + number + " outside the range of a double (finite numbers only)");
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
