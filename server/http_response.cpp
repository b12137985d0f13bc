#include "server/http_response.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {

// Messages quote what the client sent (a path, a query value, a header), which need not be
// UTF-8: such bytes are written as U+FFFD, never thrown on.
std::string renderJson(const nlohmann::json& body) {
  return body.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void sendJson(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(renderJson(body), kJsonType);
}

void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, const std::string& field) {
  sendJson(res, status, {{"error", {{"code", code}, {"message", message}, {"field", field}}}});
}

}  // namespace gaitopt::server
