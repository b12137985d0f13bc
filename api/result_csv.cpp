#include "api/result_csv.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "api/result_keys.hpp"

namespace gaitopt::api {
namespace {

using namespace result_keys;

void appendNumber(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  out += buf;
}

void appendRow(std::string& out, const nlohmann::json& values) {
  for (const auto& v : values) {
    out += ',';
    appendNumber(out, v.get<double>());
  }
}

}  // namespace

std::string resultCsv(const std::string& result_json) {
  try {
    const nlohmann::json r = nlohmann::json::parse(result_json);
    const auto& coordinates = r.at(kModel).at(kCoordinates);
    const auto& actuated = r.at(kModel).at(kActuated);
    const auto& tr = r.at(kTrajectory);
    std::string out = "t,phase";
    auto columns = [&out](const char* prefix, const nlohmann::json& names) {
      for (const auto& name : names) out.append(",").append(prefix).append(name.get<std::string>());
    };
    for (const char* prefix : {"q.", "qd.", "qdd."}) columns(prefix, coordinates);
    for (const char* prefix : {"tau.", "power."}) columns(prefix, actuated);
    const bool free_base = r.at(kModel).value(kBase, "planar") == "free";
    out += free_base ? ",grf.x,grf.y,grf.z\n" : ",grf.x,grf.z\n";
    const std::string no_force = free_base ? ",,," : ",,";
    const std::size_t n = tr.at(kT).size();
    for (std::size_t i = 0; i < n; ++i) {
      appendNumber(out, tr.at(kT).at(i).get<double>());
      out.append(",").append(tr.at(kPhase).at(i).get<std::string>());
      for (const char* key : {kQ, kQd, kQdd, kTau, kPower}) appendRow(out, tr.at(key).at(i));
      const auto& grf = tr.at(kGrf).at(i);
      if (grf.is_null()) {
        out += no_force;
      } else {
        appendRow(out, grf);
      }
      out += '\n';
    }
    return out;
  } catch (const nlohmann::json::exception& e) {
    throw ApiError("invalid_result", "", std::string("not a gaitopt result: ") + e.what());
  }
}

}  // namespace gaitopt::api
