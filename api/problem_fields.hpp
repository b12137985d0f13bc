// The core's errors about a job turned into the job's own: one table from the item a
// ProblemError or ModelError names to the JSON path of the job field that set it.
#pragma once

#include <string>

#include "api/api_error.hpp"
#include "core/model/model_error.hpp"
#include "core/problem/problem_error.hpp"

namespace gaitopt::api {

// The JSON path of the job field behind `error` ("gait.stride", "model.mirror[1][0]",
// "initial_guess.z0p[12]"); for a bundled model, whose contacts and mirror map come from the
// catalog, those are "model.bundled".
std::string jobPath(const ProblemError& error, bool bundled_model);

// ApiError("invalid_model" for the model's items, else "invalid_job", path, "path: message").
[[noreturn]] void throwJobError(const ProblemError& error, bool bundled_model);
// A ModelError raised while the problem was built (a contact or joint name the model lacks).
[[noreturn]] void throwJobError(const ModelError& error, bool bundled_model);

}  // namespace gaitopt::api
