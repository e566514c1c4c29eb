// The embedded web assets (web_assets.h) as routes: `vla serve`'s console and `vla board`'s
// dashboard serve the same files the same way, each with its own page at "/".
#pragma once

#include <string_view>

#include "vla/serve/router.h"

namespace vla::serve {

// GET <path> for every embedded asset (no auth: the page must load to ask for a token; never
// cached stale), and GET / for the asset at `home` ("/index.html", "/board.html").
void add_web_asset_routes(Router& router, std::string_view home);

}  // namespace vla::serve
