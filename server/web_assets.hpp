// The web page's files (server/web/), compiled into gaitoptd so that it serves the page it was
// built with wherever it runs, like the OpenAPI document. Generated at build time by
// server/embed_web_assets.cmake.
#pragma once

#include <string_view>
#include <vector>

namespace gaitopt::server {

struct WebAsset {
  std::string_view name;          // the file's name in server/web/, e.g. "app.js"
  std::string_view content_type;  // from its extension
  std::string_view body;
};

const std::vector<WebAsset>& webAssets();

}  // namespace gaitopt::server
