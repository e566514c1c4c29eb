#include "vla/serve/access.h"

#include <algorithm>
#include <cctype>

namespace vla::serve {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// "http://host:port" → "host:port"; nullopt for "null" or anything without a scheme.
std::optional<std::string> origin_authority(std::string_view origin) {
  const auto scheme_end = origin.find("://");
  if (scheme_end == std::string_view::npos) return std::nullopt;
  std::string_view rest = origin.substr(scheme_end + 3);
  const auto slash = rest.find('/');
  return lower(rest.substr(0, slash));
}

}  // namespace

bool is_loopback_host(std::string_view host) {
  const std::string h = lower(host);
  return h == "localhost" || h == "::1" || h == "[::1]" || h.starts_with("127.");
}

bool tokens_equal(std::string_view a, std::string_view b) {
  // Length differences still leak, which is fine: the token's length is not the secret.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

std::optional<std::string> presented_token(const Request& request) {
  if (auto auth = request.header("authorization")) {
    for (std::string_view scheme : {"Bearer ", "Api-Key "}) {
      if (auth->size() > scheme.size() && lower(auth->substr(0, scheme.size())) == lower(scheme)) {
        return std::string(auth->substr(scheme.size()));
      }
    }
  }
  if (auto it = request.query.find("token"); it != request.query.end()) return it->second;
  return std::nullopt;
}

std::string host_of(std::string_view host_and_port) {
  if (host_and_port.starts_with("[")) {
    const auto close = host_and_port.find(']');
    return std::string(
        host_and_port.substr(0, close == std::string_view::npos ? close : close + 1));
  }
  return std::string(host_and_port.substr(0, host_and_port.find(':')));
}

std::optional<Response> AccessPolicy::check(const Request& request, bool needs_token) const {
  const std::string host = lower(request.header("host").value_or(""));
  if (loopback_bind_ && !host.empty() && !is_loopback_host(host_of(host))) {
    return error_response(
        403, "this server is bound to loopback; Host '" + host + "' is not a loopback name");
  }
  if (auto origin = request.header("origin")) {
    const auto authority = origin_authority(*origin);
    if (!authority || *authority != host) {
      return error_response(403, "cross-origin request refused: Origin '" + std::string(*origin) +
                                     "' is not this server");
    }
  }
  if (needs_token && token_required()) {
    const auto token = presented_token(request);
    if (!token) {
      Response r = error_response(401,
                                  "this endpoint needs a token: send 'Authorization: Bearer "
                                  "<token>' (or ?token=<token> on WebSocket URLs)");
      r.headers["WWW-Authenticate"] = "Bearer";
      return r;
    }
    if (!tokens_equal(*token, token_)) return error_response(403, "wrong token");
  }
  return std::nullopt;
}

}  // namespace vla::serve
