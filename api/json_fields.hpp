// Reading JSON the strict way (api/ internal): every value checked for its type and range, every
// error an ApiError("invalid_job", PATH, "PATH: problem") with PATH the value's JSON path
// ("gait.stride", "model.mirror[1][0]"), unknown keys rejected with the nearest known key.
#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/api_error.hpp"

namespace gaitopt::api::json_fields {

using nlohmann::json;

// PATH.key and PATH[i] (the root's path is empty).
std::string child(const std::string& path, const std::string& key);
std::string element(const std::string& path, std::size_t index);

// An ApiError("invalid_job", path, "path: problem") (or "problem" alone at the root).
[[noreturn]] void fail(const std::string& path, const std::string& problem,
                       const std::string& code = "invalid_job");

// `text` parsed strictly, for documents a client sends (`what`: "the job"): not JSON, a key
// twice in one object, nesting deeper than kMaxDepth and numbers beyond a double are
// ApiErrors naming the JSON path where they are ("invalid_json", or "invalid_job" for a number
// out of range), rather than a last key silently winning or a number becoming infinite.
inline constexpr int kMaxDepth = 32;
json parseDocument(const std::string& text, const std::string& what);

// "a string", "an array", ... for messages.
std::string typeName(const json& value);

// An object whose keys must all be in `known`; the constructor rejects the first unknown key
// with the nearest known one as a suggestion.
class Object {
 public:
  Object(const json& value, std::string path, std::initializer_list<const char*> known);
  const std::string& path() const { return path_; }
  bool has(const std::string& key) const;
  const json& at(const std::string& key) const;  // fails naming the missing key
  std::string pathOf(const std::string& key) const { return child(path_, key); }

 private:
  const json& value_;
  std::string path_;
};

double number(const json& value, const std::string& path);  // finite number
int integer(const json& value, const std::string& path);    // integer in int's range
bool boolean(const json& value, const std::string& path);
std::string string(const json& value, const std::string& path);
std::vector<std::string> strings(const json& value, const std::string& path);
// An array of exactly `size` finite numbers (any size >= 1 when size < 0).
Eigen::VectorXd vector(const json& value, const std::string& path, int size = -1);

// Edit distance, for "did you mean" suggestions.
std::size_t editDistance(const std::string& a, const std::string& b);

}  // namespace gaitopt::api::json_fields
