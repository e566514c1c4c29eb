// Where a browser on this machine reaches a server bound per `config` on `port`.
#pragma once

#include <string>

#include "vla/serve/server_config.h"

namespace vla::serve {

// "http://127.0.0.1:PORT/" (0.0.0.0 is reached at 127.0.0.1, IPv6 hosts get brackets), with
// "#token=T" when a token is set and `with_token`: the page reads it from the fragment, which
// the browser never sends to the server.
std::string server_url(const ServerConfig& config, int port, bool with_token);

}  // namespace vla::serve
