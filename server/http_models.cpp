// The models resource: the bundled models of the catalog.
#include <nlohmann/json.hpp>

#include "api/model_json.hpp"
#include "server/http_api.hpp"
#include "server/http_response.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {

void HttpApi::renderModels() {
  nlohmann::json models = nlohmann::json::array();
  for (const api::BundledModel& m : catalog_.models()) {
    models.push_back({{"name", m.name},
                      {"description", m.description},
                      {"links", {{"self", "/v1/models/" + m.name}}}});
    model_json_[m.name] = renderJson(api::describeModel(catalog_, m));
  }
  model_list_json_ = renderJson({{"models", models}});
}

void HttpApi::listModels(const httplib::Request&, httplib::Response& res) {
  res.status = 200;
  res.set_content(model_list_json_, kJsonType);
}

void HttpApi::getModel(const httplib::Request& req, httplib::Response& res) {
  const auto it = model_json_.find(req.matches[1]);
  if (it == model_json_.end()) {
    sendError(res, 404, "not_found",
              "no bundled model " + std::string(req.matches[1]) + " (GET /v1/models)", "name");
    return;
  }
  res.status = 200;
  res.set_content(it->second, kJsonType);
}

}  // namespace gaitopt::server
