// A bundled model described as JSON (GET /v1/models/{name}; api/openapi.yaml, BundledModel-
// Description): {"name", "description", "base": "planar", "base_link", "mass_kg",
// "coordinates" (names of q: actuated joints, then base_pitch, base_x, base_z), "actuated",
// "contacts": {"left": {"link", "point" [m, link frame]}, "right": ...}, "mirror" ([left,
// right] joint pairs), "gravity" [m/s^2]}.
#pragma once

#include <nlohmann/json.hpp>

#include "api/model_catalog.hpp"

namespace gaitopt::api {

// Builds the model from its URDF; throws ApiError when it does not build.
nlohmann::json describeModel(const ModelCatalog& catalog, const BundledModel& entry);

}  // namespace gaitopt::api
