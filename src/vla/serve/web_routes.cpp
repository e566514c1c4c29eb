#include "vla/serve/web_routes.h"

#include <string>

#include "vla/serve/web_assets.h"

namespace vla::serve {

void add_web_asset_routes(Router& router, std::string_view home) {
  for (const WebAsset& asset : web_assets()) {
    const WebAsset* a = &asset;
    const Handler serve_asset = [a](const Request&) {
      Response res;
      res.content_type = std::string(a->content_type);
      res.body = std::string(a->bytes);
      res.headers["Cache-Control"] = "no-cache";
      return res;
    };
    router.add({"GET", std::string(asset.path), serve_asset, false, false});
    if (asset.path == home) router.add({"GET", "/", serve_asset, false, false});
  }
}

}  // namespace vla::serve
