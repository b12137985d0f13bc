// The web page (server/web/, compiled in by web_assets): GET / and its files under /web/.
// They are served without the token, since the page itself holds no data: it asks for the
// token and sends it on every /v1 call. Each answer carries a Content-Security-Policy that
// allows only this origin's files (no inline script, no other host), so that a value from a
// job can never run as code in the page; nosniff is on every answer (http_api.cpp).
#include <string>
#include <string_view>

#include "server/http_api.hpp"
#include "server/http_response.hpp"
#include "server/web_assets.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

constexpr const char* kContentSecurityPolicy =
    "default-src 'self'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

const WebAsset* findWebAsset(std::string_view name) {
  for (const WebAsset& a : webAssets())
    if (a.name == name) return &a;
  return nullptr;
}

void sendWebAsset(httplib::Response& res, const WebAsset& asset) {
  res.set_header("Content-Security-Policy", kContentSecurityPolicy);
  res.set_header("Referrer-Policy", "no-referrer");
  // Revalidated on every load, so a rebuilt server's page replaces the cached one at once.
  res.set_header("Cache-Control", "no-cache");
  res.status = 200;
  res.set_content(asset.body.data(), asset.body.size(), std::string(asset.content_type).c_str());
}

}  // namespace

void HttpApi::getWebApp(const httplib::Request&, httplib::Response& res) {
  sendWebAsset(res, *findWebAsset("index.html"));
}

void HttpApi::getWebAsset(const httplib::Request& req, httplib::Response& res) {
  const WebAsset* asset = findWebAsset(std::string(req.matches[1]));
  if (asset == nullptr) {
    sendError(res, 404, "not_found", "no file " + std::string(req.matches[1]) + " in the web page",
              "file");
    return;
  }
  sendWebAsset(res, *asset);
}

}  // namespace gaitopt::server
