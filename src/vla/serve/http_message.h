// Request and Response: the plain HTTP messages the router and the API handlers see. Kept free
// of Boost.Beast so that only http_server.cpp and websocket_session.cpp compile Beast; the
// server converts to and from these at its boundary.
//
// Header names are stored lower-case (HTTP header names are case-insensitive); `target` is the
// path without the query string, which is split into `query`.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace vla::serve {

struct Request {
  std::string method;                          // "GET", "POST", ...
  std::string target;                          // path only, e.g. "/v1/act"
  std::map<std::string, std::string> query;    // decoded ?a=b&c=d
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  std::string peer;  // remote address, for logs

  // The header's value, or nullopt; `name` must be lower-case.
  std::optional<std::string_view> header(std::string_view name) const;
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;  // extra headers (Cache-Control, ...)
};

// {"error": message} with `status` (4xx/5xx). The message is for the client: it names what was
// wrong with the request and never carries internals.
Response error_response(int status, std::string_view message);
// A JSON text body (already serialized) with status 200 unless told.
Response json_response(std::string json_text, int status = 200);
// A JSON value as a 200 body. Invalid UTF-8 in its strings (client bytes quoted back) is
// replaced, never thrown on.
Response json_value_response(const nlohmann::json& value);

// ASCII lower case (header names, file extensions, query words); other bytes unchanged.
std::string ascii_lower(std::string_view text);

// Splits "/a/b?x=1&y=%20" into the path and the decoded query parameters. Malformed percent
// escapes are kept literally (the router then fails to match rather than crash).
void split_target(std::string_view raw_target, std::string& path,
                  std::map<std::string, std::string>& query);

}  // namespace vla::serve
