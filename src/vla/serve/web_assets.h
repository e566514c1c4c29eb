// The web UI (web/ in the source tree), embedded in the binary at build time: CMake runs
// embed_web_assets.cmake over web/*.{html,js,css,svg} and compiles the generated table, so
// `vla serve` needs no files next to it and the page can never come from elsewhere.
#pragma once

#include <span>
#include <string_view>

namespace vla::serve {

struct WebAsset {
  std::string_view path;          // URL path, e.g. "/index.html", "/app.js"
  std::string_view content_type;  // "text/html; charset=utf-8", ...
  std::string_view bytes;
};

std::span<const WebAsset> web_assets();
// nullptr when unknown; "/" is "/index.html".
const WebAsset* find_web_asset(std::string_view path);

}  // namespace vla::serve
