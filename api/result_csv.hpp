// The trajectory of a result as a CSV table (RFC 4180, one header line, one row per sample):
//   t [s], phase, q.NAME (one per coordinate [rad or m]), qd.NAME [/s], qdd.NAME [/s^2],
//   tau.NAME (one per actuated joint [N m]), power.NAME [W], grf.x, grf.z [N] (planar) or
//   grf.x, grf.y, grf.z (free base)
// NAME as in the result's model.coordinates / model.actuated; grf is empty in flight. Numbers
// are printed with 17 significant digits, so they read back to the same doubles.
#pragma once

#include <string>

#include "api/api_error.hpp"

namespace gaitopt::api {

// The CSV of a result JSON text (api/result_json.hpp). Throws ApiError("invalid_result", ...)
// when the text is not such a result.
std::string resultCsv(const std::string& result_json);

}  // namespace gaitopt::api
