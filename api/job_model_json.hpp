// A job's "model" object read (api/ internal, for parseJob): a bundled model from the catalog or
// a URDF given inline, built into its Model with the contacts left_foot and right_foot, and its
// mirror map as the job names it (the core checks the map when it builds the problem). Throws
// ApiError naming the field.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"

namespace gaitopt::api {

inline constexpr const char* kLeftContact = "left_foot";
inline constexpr const char* kRightContact = "right_foot";

// A job's model as parsed, with its mirror map as the job names it.
struct ParsedModel {
  JobModel model;
  std::vector<std::pair<std::string, std::string>> mirror;
  std::vector<std::string> mirror_negate;
};

ParsedModel parseJobModel(const nlohmann::json& value, const ModelCatalog& catalog);

}  // namespace gaitopt::api
