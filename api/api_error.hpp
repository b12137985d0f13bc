// The error api/ reports for bad input: a machine-readable code, a message for people, and the
// JSON field (dotted path) or file it is about. Later served as {"error": {code, message, field}}.
#pragma once

#include <stdexcept>
#include <string>

namespace gaitopt::api {

class ApiError : public std::runtime_error {
 public:
  ApiError(std::string code, std::string field, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)), field_(std::move(field)) {}
  const std::string& code() const { return code_; }
  const std::string& field() const { return field_; }

 private:
  std::string code_;
  std::string field_;
};

}  // namespace gaitopt::api
