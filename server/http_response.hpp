// The answers every handler of the HTTP API (server/http_*.cpp) gives: JSON bodies and the one
// error shape {"error": {"code", "message", "field"}}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace httplib {
struct Response;
}

namespace gaitopt::server {

inline constexpr const char* kJsonType = "application/json";

// Indented, with a final newline, so that curl output ends its line.
std::string renderJson(const nlohmann::json& body);

void sendJson(httplib::Response& res, int status, const nlohmann::json& body);

// `field` names what was wrong: the job's JSON path, the query parameter or the header.
void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, const std::string& field = "");

}  // namespace gaitopt::server
