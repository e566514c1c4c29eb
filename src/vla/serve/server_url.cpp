#include "vla/serve/server_url.h"

namespace vla::serve {

std::string server_url(const ServerConfig& config, int port, bool with_token) {
  std::string host = config.host;
  if (host == "0.0.0.0") host = "127.0.0.1";
  if (host.find(':') != std::string::npos && !host.starts_with("[")) host = "[" + host + "]";
  std::string url = "http://" + host + ":" + std::to_string(port) + "/";
  if (with_token && !config.token.empty()) url += "#token=" + config.token;
  return url;
}

}  // namespace vla::serve
