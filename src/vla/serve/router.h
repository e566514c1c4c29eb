// Router: REST dispatch by (method, exact path). Beast-free; the HTTP server calls dispatch()
// for every plain (non-WebSocket) request.
//
// Contract: a path that exists with another method answers 405 with an Allow header; an unknown
// path answers 404; a handler that throws vla::Error answers 400 (422 for kUnsupported) with its
// message; kInternal / kIo errors and any other exception answer 500 with a generic message (the
// details go to the server log, never to the client).
// Handlers marked `blocking` (policy inference) are run by the server on its worker pool instead
// of an I/O thread.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "vla/serve/http_message.h"

namespace vla::serve {

using Handler = std::function<Response(const Request&)>;

struct Route {
  std::string method;
  std::string path;
  Handler handler;
  bool blocking = false;    // may take long (inference): run off the I/O threads
  bool needs_token = true;  // checked by the server when a token is configured
};

class Router {
 public:
  void add(Route route);
  // The route for (method, path), or nullptr. `*path_known` tells a 405 from a 404.
  const Route* find(const std::string& method, const std::string& path,
                    bool* path_known = nullptr) const;
  // Finds and runs the route, turning every failure into an error Response.
  Response dispatch(const Request& request) const;
  // Runs one route's handler with the same error mapping as dispatch().
  static Response run(const Route& route, const Request& request);
  // "GET, POST" for a known path (405 responses).
  std::string allowed_methods(const std::string& path) const;

 private:
  std::vector<Route> routes_;
};

}  // namespace vla::serve
