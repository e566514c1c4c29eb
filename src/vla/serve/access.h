// Access rules of the server, in one place so that HTTP and WebSocket apply the same ones:
//   * a token, when configured, is required on every /v1/ endpoint and on both WebSockets;
//     it comes as "Authorization: Bearer T" (or openpi's "Authorization: Api-Key T"), or as
//     ?token=T where a browser cannot set headers (WebSocket URLs);
//   * binding a non-loopback address without a token is refused (see ServerConfig::validate);
//   * a request that carries an Origin header must come from the page's own origin (same host
//     and port as the Host header) — this stops other web sites from driving the robot through
//     the user's browser; clients without an Origin (curl, robots, openpi) are not browsers;
//   * on a loopback bind the Host header must name a loopback host (DNS-rebinding defence):
//     "localhost", a canonical dotted-quad 127.x.y.z, or "[::1]" — never a DNS name that merely
//     starts like one ("127.evil.com", "localhost.evil.com"). "0.0.0.0" (where openpi's client
//     connects) passes only without an Origin header, i.e. never from a browser page.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "vla/serve/http_message.h"

namespace vla::serve {

// Whether `host` (a bind address, or the host part of a Host header without its port) names
// this machine's loopback: "localhost" (any case), an IPv4 literal of 127.0.0.0/8 in canonical
// dotted-quad form ("127.0.0.1", not "0x7f.1" nor "127.1"), or the IPv6 loopback, bare or in
// brackets ("::1", "[::1]", also ::ffff:127.x.y.z). Everything else is not, in particular DNS
// names such as "127.evil.com" or "127.0.0.1.evil.com".
bool is_loopback_host(std::string_view host);

// The host and port of a Host header ("host", "host:port", "[v6]:port"); the host keeps its
// brackets. nullopt when malformed: empty host, a port that is not 1-5 digits, an unbracketed
// IPv6 address, stray brackets.
struct Authority {
  std::string host;
  std::string port;  // "" when absent
};
std::optional<Authority> parse_authority(std::string_view host_and_port);

// Constant-time comparison, so the time to reject does not reveal how much of a guess was right.
bool tokens_equal(std::string_view a, std::string_view b);

// The token a request presents, if any (header first, then ?token=).
std::optional<std::string> presented_token(const Request& request);

// Host part of "host:port", "[::1]:8000" or "host".
std::string host_of(std::string_view host_and_port);

class AccessPolicy {
 public:
  AccessPolicy(std::string token, bool loopback_bind)
      : token_(std::move(token)), loopback_bind_(loopback_bind) {}

  bool token_required() const { return !token_.empty(); }
  // nullopt when allowed; otherwise the status (401/403) and message to answer with.
  std::optional<Response> check(const Request& request, bool needs_token) const;

 private:
  std::string token_;
  bool loopback_bind_;
};

}  // namespace vla::serve
