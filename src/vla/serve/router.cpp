#include "vla/serve/router.h"

#include <exception>

#include "vla/core/error.h"
#include "vla/core/log.h"

namespace vla::serve {

void Router::add(Route route) {
  routes_.push_back(std::move(route));
}

const Route* Router::find(const std::string& method, const std::string& path,
                          bool* path_known) const {
  bool known = false;
  const Route* match = nullptr;
  for (const Route& r : routes_) {
    if (r.path != path) continue;
    known = true;
    if (r.method == method) match = &r;
  }
  if (path_known) *path_known = known;
  return match;
}

std::string Router::allowed_methods(const std::string& path) const {
  std::string out;
  for (const Route& r : routes_) {
    if (r.path != path) continue;
    if (!out.empty()) out += ", ";
    out += r.method;
  }
  return out;
}

Response Router::run(const Route& route, const Request& request) {
  try {
    return route.handler(request);
  } catch (const Error& e) {
    if (e.category() == ErrorCategory::kInternal || e.category() == ErrorCategory::kIo) {
      log::warn("serve: {} {} failed: {}", request.method, request.target, e.what());
      return error_response(500, "internal error while handling the request");
    }
    return error_response(e.category() == ErrorCategory::kUnsupported ? 422 : 400, e.what());
  } catch (const std::exception& e) {
    // Internals stay in the server log; the client learns only that it failed.
    log::warn("serve: {} {} failed: {}", request.method, request.target, e.what());
    return error_response(500, "internal error while handling the request");
  }
}

Response Router::dispatch(const Request& request) const {
  bool known = false;
  const Route* route = find(request.method, request.target, &known);
  if (route == nullptr) {
    if (!known) return error_response(404, "no such endpoint: " + request.target);
    Response r =
        error_response(405, "method " + request.method + " not allowed on " + request.target +
                                " (allowed: " + allowed_methods(request.target) + ")");
    r.headers["Allow"] = allowed_methods(request.target);
    return r;
  }
  return run(*route, request);
}

}  // namespace vla::serve
