#include "api/json_fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace gaitopt::api::json_fields {

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string element(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

void fail(const std::string& path, const std::string& problem, const std::string& code) {
  throw ApiError(code, path, path.empty() ? problem : path + ": " + problem);
}

namespace {

// nlohmann's messages start with "[json.exception.parse_error.101] ": the client needs the rest.
std::string withoutExceptionTag(const std::string& what) {
  const std::size_t end = what.rfind("] ", 64);
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2)
                                                                            : what;
}

}  // namespace

json parseDocument(const std::string& text, const std::string& what) {
  // The open containers, outermost first: their paths, and the key or index being read.
  struct Open {
    std::string path;
    bool object;
    std::string key;
    std::size_t index = 0;
    std::set<std::string> keys;
  };
  std::vector<Open> open;
  const auto here = [&]() -> std::string {
    if (open.empty()) return "";
    const Open& o = open.back();
    if (!o.object) return element(o.path, o.index);
    return o.key.empty() ? o.path : child(o.path, o.key);  // before its first key: the object
  };
  const auto valueDone = [&] {
    if (!open.empty() && !open.back().object) ++open.back().index;
  };
  using event = json::parse_event_t;
  const json::parser_callback_t track = [&](int, event e, json& parsed) {
    switch (e) {
      case event::object_start:
      case event::array_start:
        if (open.size() >= static_cast<std::size_t>(kMaxDepth))
          fail(here(), "nests deeper than " + std::to_string(kMaxDepth) + " levels",
               "invalid_json");
        open.push_back({here(), e == event::object_start, "", 0, {}});
        break;
      case event::key:
        open.back().key = parsed.get<std::string>();
        if (!open.back().keys.insert(open.back().key).second)
          fail(here(), "appears twice in its object (which one is meant is ambiguous)",
               "invalid_json");
        break;
      case event::object_end:
      case event::array_end:
        open.pop_back();
        valueDone();
        break;
      case event::value:
        valueDone();
        break;
    }
    return true;
  };
  try {
    return json::parse(text, track);
  } catch (const json::out_of_range& e) {  // 1e400: valid JSON, beyond a double
    fail(here(), "is beyond the range of a double (" + withoutExceptionTag(e.what()) + ")");
  } catch (const json::exception& e) {
    fail(here(), what + " is not valid JSON: " + withoutExceptionTag(e.what()), "invalid_json");
  }
}

std::string typeName(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

Object::Object(const json& value, std::string path, std::initializer_list<const char*> known)
    : value_(value), path_(std::move(path)) {
  if (!value_.is_object()) fail(path_, "must be an object, got " + typeName(value_));
  for (const auto& item : value_.items()) {
    const std::string& key = item.key();
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) continue;
    std::string message = "unknown key";
    std::string nearest;
    std::size_t best = std::numeric_limits<std::size_t>::max();
    for (const char* k : known) {
      const std::size_t d = editDistance(key, k);
      if (d < best) best = d, nearest = k;
    }
    if (!nearest.empty() && best <= std::max<std::size_t>(2, key.size() / 3))
      message += " (did you mean '" + nearest + "'?)";
    std::string list;
    for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    fail(child(path_, key), message + "; known keys here: " + list);
  }
}

bool Object::has(const std::string& key) const { return value_.contains(key); }

const json& Object::at(const std::string& key) const {
  if (!has(key)) fail(child(path_, key), "missing");
  return value_.at(key);
}

double number(const json& value, const std::string& path) {
  if (!value.is_number()) fail(path, "must be a number, got " + typeName(value));
  const double v = value.get<double>();
  if (!std::isfinite(v)) fail(path, "must be finite");
  return v;
}

int integer(const json& value, const std::string& path) {
  if (!value.is_number_integer()) fail(path, "must be an integer, got " + typeName(value));
  if (value.is_number_unsigned()) {
    if (value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      fail(path, "too large");
  } else {
    const std::int64_t v = value.get<std::int64_t>();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail(path, "out of range");
  }
  return value.get<int>();
}

bool boolean(const json& value, const std::string& path) {
  if (!value.is_boolean()) fail(path, "must be true or false, got " + typeName(value));
  return value.get<bool>();
}

std::string string(const json& value, const std::string& path) {
  if (!value.is_string()) fail(path, "must be a string, got " + typeName(value));
  return value.get<std::string>();
}

std::vector<std::string> strings(const json& value, const std::string& path) {
  if (!value.is_array()) fail(path, "must be an array of strings, got " + typeName(value));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < value.size(); ++i) out.push_back(string(value[i], element(path, i)));
  return out;
}

Eigen::VectorXd vector(const json& value, const std::string& path, int size) {
  if (!value.is_array()) fail(path, "must be an array of numbers, got " + typeName(value));
  if (size >= 0 && static_cast<int>(value.size()) != size)
    fail(path,
         "must have " + std::to_string(size) + " entries, got " + std::to_string(value.size()));
  if (value.empty()) fail(path, "must not be empty");
  Eigen::VectorXd out(static_cast<Eigen::Index>(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i)
    out(static_cast<Eigen::Index>(i)) = number(value[i], element(path, i));
  return out;
}

}  // namespace gaitopt::api::json_fields
