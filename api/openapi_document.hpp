// api/openapi.yaml, compiled in (generated from the file at configure time), so gaitoptd
// serves the document it was built with wherever it runs.
#pragma once

#include <string_view>

namespace gaitopt::api {

std::string_view openapiYaml();

}  // namespace gaitopt::api
