// The bearer token of gaitoptd and its client: the first line of a file, trailing blanks
// removed (a file, so the token never appears in a command line or the process list).
#pragma once

#include <string>

#include "api/api_error.hpp"

namespace gaitopt::api {

// Throws ApiError("not_found", path, ...) when the file cannot be read and
// ApiError("invalid_token", path, ...) when its first line is empty.
std::string readTokenFile(const std::string& path);

}  // namespace gaitopt::api
