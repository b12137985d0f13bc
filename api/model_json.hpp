// A bundled model described as JSON (GET /v1/models/{name}; api/openapi.yaml, BundledModel-
// Description): {"name", "description", "base" (the default), "bases" (every base it runs
// on: "planar", "free"), "base_link", "mass_kg", "coordinates" (names of q on the default
// base: actuated joints, then the base's: base_pitch, base_x, base_z planar; base_yaw,
// base_pitch, base_roll, base_x, base_y, base_z free), "actuated", "contacts": {"left":
// {"link", "point" [m, link frame]}, "right": ...}, "mirror" ([left, right] joint pairs),
// "mirror_negate" (joints the reflection negates), "gravity" [m/s^2]}.
#pragma once

#include <nlohmann/json.hpp>

#include "api/model_catalog.hpp"

namespace gaitopt::api {

// Builds the model from its URDF; throws ApiError when it does not build.
nlohmann::json describeModel(const ModelCatalog& catalog, const BundledModel& entry);

}  // namespace gaitopt::api
