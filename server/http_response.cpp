#include "server/http_response.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {

std::string renderJson(const nlohmann::json& body) { return body.dump(2) + "\n"; }

void sendJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(renderJson(body), kJsonType);
}

void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, const std::string& field) {
  sendJson(res, status, {{"error", {{"code", code}, {"message", message}, {"field", field}}}});
}

}  // namespace gaitopt::server
