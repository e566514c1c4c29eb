// Parsing of JSON request bodies with the error messages a client can act on: invalid JSON
// (with the byte offset), invalid UTF-8, not an object, unknown fields (each endpoint lists the
// fields it accepts, so a typo like "instuction" is an error instead of being ignored), numbers
// beyond a double's range (1e999), named by the field that holds them.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace vla::serve {

// An empty body is {} when `empty_ok`. Throws vla::Error (invalid argument).
nlohmann::json parse_json_object(const std::string& body,
                                 std::initializer_list<std::string_view> allowed_fields,
                                 bool empty_ok = false);

// Typed field readers: nullopt-like defaults when absent, vla::Error naming the field on a
// wrong type.
std::string string_field(const nlohmann::json& object, std::string_view name,
                         const std::string& fallback = "");
std::uint64_t uint_field(const nlohmann::json& object, std::string_view name,
                         std::uint64_t fallback);

}  // namespace vla::serve
