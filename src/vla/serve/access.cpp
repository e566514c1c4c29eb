#include "vla/serve/access.h"

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <cctype>

#include "vla/serve/http_message.h"

namespace vla::serve {

namespace {

// "http://host:port" → "host:port"; nullopt for "null" or anything without a scheme.
std::optional<std::string> origin_authority(std::string_view origin) {
  const auto scheme_end = origin.find("://");
  if (scheme_end == std::string_view::npos) return std::nullopt;
  std::string_view rest = origin.substr(scheme_end + 3);
  const auto slash = rest.find('/');
  return ascii_lower(rest.substr(0, slash));
}

}  // namespace

namespace {

// An IPv4 literal in 127/8 written exactly as inet_ntop writes it, so that no resolver (and no
// browser) could read the same text as a name.
bool is_loopback_v4(const std::string& text) {
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address_v4(text, ec);
  return !ec && a.is_loopback() && a.to_string() == text;
}

bool is_loopback_v6(const std::string& text) {
  if (text.find('%') != std::string::npos) return false;  // a scope id names an interface
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address_v6(text, ec);
  if (ec) return false;
  if (a.is_loopback()) return true;
  return a.is_v4_mapped() &&
         boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, a).is_loopback();
}

bool all_digits(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

bool is_loopback_host(std::string_view host) {
  const std::string h = ascii_lower(host);
  if (h == "localhost") return true;
  if (h.size() > 2 && h.front() == '[' && h.back() == ']') {
    return is_loopback_v6(h.substr(1, h.size() - 2));
  }
  if (h.find(':') != std::string::npos) return is_loopback_v6(h);  // a bare bind address
  return is_loopback_v4(h);
}

std::optional<Authority> parse_authority(std::string_view text) {
  Authority out;
  std::string_view rest;
  if (text.starts_with("[")) {
    const auto close = text.find(']');
    if (close == std::string_view::npos || close < 2) return std::nullopt;
    out.host = std::string(text.substr(0, close + 1));
    rest = text.substr(close + 1);
  } else {
    const auto colon = text.find(':');
    out.host = std::string(text.substr(0, colon));
    if (colon != std::string_view::npos) rest = text.substr(colon);
    if (out.host.empty() || out.host.find_first_of("[]") != std::string::npos) return std::nullopt;
  }
  if (!rest.empty()) {
    if (rest.front() != ':') return std::nullopt;
    out.port = std::string(rest.substr(1));
    if (out.port.empty() || out.port.size() > 5 || !all_digits(out.port)) return std::nullopt;
  }
  return out;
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
      if (auth->size() > scheme.size() &&
          ascii_lower(auth->substr(0, scheme.size())) == ascii_lower(scheme)) {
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
  const std::string host = ascii_lower(request.header("host").value_or(""));
  const auto origin = request.header("origin");
  if (loopback_bind_ && !host.empty()) {
    const auto authority = parse_authority(host);
    const bool loopback = authority && is_loopback_host(authority->host);
    // openpi's client connects to ws://0.0.0.0:PORT (which reaches loopback); a page in a browser
    // always sends an Origin, so it cannot use this name to get past the check.
    const bool any_address = authority && authority->host == "0.0.0.0" && !origin;
    if (!loopback && !any_address) {
      return error_response(
          403, "this server is bound to loopback; Host '" + host + "' is not a loopback name");
    }
  }
  if (origin) {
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
