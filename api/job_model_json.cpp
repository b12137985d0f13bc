#include "api/job_model_json.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "api/json_fields.hpp"
#include "api/problem_fields.hpp"
#include "api/result_keys.hpp"
#include "core/model/urdf_parser.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;
using namespace json_fields;

[[noreturn]] void failModel(const std::string& path, const std::string& problem) {
  fail(path, problem, "invalid_model");
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

ContactSpec parseContact(const json& value, const std::string& path, const std::string& name) {
  const Object c(value, path, {"link", "point"});
  ContactSpec spec;
  spec.name = name;
  spec.link = string(c.at("link"), c.pathOf("link"));
  spec.point_L = vector(c.at("point"), c.pathOf("point"), 3);
  return spec;
}

// The mirror pairs of an inline model, checked for their shape only (the core checks the map).
std::vector<std::pair<std::string, std::string>> parseMirror(const json& mirror,
                                                             const std::string& path) {
  if (!mirror.is_array())
    fail(path, "must be an array of [left joint, right joint] pairs, got " + typeName(mirror));
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t i = 0; i < mirror.size(); ++i) {
    const std::string p = element(path, i);
    if (!mirror[i].is_array() || mirror[i].size() != 2)
      fail(p, "must be a pair [left joint, right joint]");
    pairs.emplace_back(string(mirror[i][0], element(p, 0)), string(mirror[i][1], element(p, 1)));
  }
  return pairs;
}

// A URDF job's model.
ParsedModel parseInlineModel(const Object& m) {
  ParsedModel parsed;
  JobModel& out = parsed.model;
  out.urdf = string(m.at("urdf"), m.pathOf("urdf"));
  if (out.urdf.find_first_not_of(" \t\r\n") == std::string::npos)
    fail(m.pathOf("urdf"), "must be URDF text, got an empty string");
  ModelOptions options;
  if (m.has("base")) {
    const std::string base = string(m.at("base"), m.pathOf("base"));
    if (base != baseName(FloatingBase::kPlanar) && base != baseName(FloatingBase::kFree))
      fail(m.pathOf("base"), "must be \"planar\" or \"free\", got \"" + base + "\"");
    options.base =
        base == baseName(FloatingBase::kFree) ? FloatingBase::kFree : FloatingBase::kPlanar;
  }
  if (m.has("gravity")) options.gravity_W = vector(m.at("gravity"), m.pathOf("gravity"), 3);
  const Object contacts(m.at("contacts"), m.pathOf("contacts"), {"left", "right"});
  out.left = parseContact(contacts.at("left"), contacts.pathOf("left"), kLeftContact);
  out.right = parseContact(contacts.at("right"), contacts.pathOf("right"), kRightContact);
  options.contacts = {out.left, out.right};
  try {
    out.model = parseUrdf(out.urdf, options);
  } catch (const ModelError& e) {
    using Code = ModelError::Code;
    if (e.code() == Code::kBadOption && e.subject() == "gravity")
      failModel(m.pathOf("gravity"), e.what());
    if (e.code() == Code::kBadInertia && e.subject() == "world")
      failModel("model",
                "no floating base: the URDF's root link is 'world', which holds the robot "
                "fixed; make the robot's own base link the root (gaitopt adds the floating "
                "base)");
    if (e.code() == Code::kUnknownLink && e.subject() == out.left.link)
      failModel(child(contacts.pathOf("left"), "link"), e.what());
    if (e.code() == Code::kUnknownLink && e.subject() == out.right.link)
      failModel(child(contacts.pathOf("right"), "link"), e.what());
    failModel(m.pathOf("urdf"), e.what());
  }
  const Model& model = *out.model;
  if (model.base_link == "world")
    failModel("model",
              "no floating base: the URDF fixes the robot to its root link 'world'; make the "
              "robot's own base link the root (gaitopt adds the floating base)");
  if (m.has("base_link")) {
    const std::string base_link = string(m.at("base_link"), m.pathOf("base_link"));
    if (base_link != model.base_link)
      failModel(m.pathOf("base_link"),
                "the URDF's root link, which becomes the floating base, is '" + model.base_link +
                    "', not '" + base_link + "'");
  }
  if (m.has("name")) {
    const std::string name = string(m.at("name"), m.pathOf("name"));
    if (name != model.name)
      failModel(m.pathOf("name"), "the URDF's robot is '" + model.name + "', not '" + name + "'");
  }
  for (const char* key : {"coordinates", "actuated"}) {
    if (!m.has(key)) continue;
    const std::vector<std::string> given = strings(m.at(key), m.pathOf(key));
    std::vector<std::string> names = model.coordinate_names;
    if (std::string(key) == "actuated") names.resize(model.n_actuated);
    if (given != names)
      failModel(m.pathOf(key), "does not match the URDF's, which are [" + joinNames(names) + "]");
  }
  parsed.mirror = parseMirror(m.at("mirror"), m.pathOf("mirror"));
  if (m.has("mirror_negate"))
    parsed.mirror_negate = strings(m.at("mirror_negate"), m.pathOf("mirror_negate"));
  return parsed;
}

ParsedModel parseBundledModel(const Object& m, const ModelCatalog& catalog) {
  const std::string name = string(m.at("bundled"), m.pathOf("bundled"));
  const BundledModel* entry = catalog.find(name);
  if (entry == nullptr) {
    std::vector<std::string> names;
    for (const BundledModel& b : catalog.models()) names.push_back(b.name);
    fail(m.pathOf("bundled"), "no bundled model '" + name + "' (bundled: " + joinNames(names) + ")",
         "unknown_model");
  }
  FloatingBase base = entry->bases.front();
  if (m.has("base")) {
    const std::string given = string(m.at("base"), m.pathOf("base"));
    std::string names;
    bool found = false;
    for (const FloatingBase b : entry->bases) {
      names += (names.empty() ? "\"" : " or \"") + std::string(baseName(b)) + "\"";
      if (given == baseName(b)) base = b, found = true;
    }
    if (!found)
      fail(m.pathOf("base"), "'" + name + "' runs on " + names + ", not \"" + given + "\"");
  }
  ParsedModel parsed;
  JobModel& out = parsed.model;
  out.bundled = name;
  try {
    out.urdf = catalog.urdf(*entry);
    out.model = catalog.build(*entry, base);
  } catch (const ApiError& e) {
    failModel(m.pathOf("bundled"), e.what());
  }
  out.left = entry->left_foot;
  out.right = entry->right_foot;
  parsed.mirror = entry->mirror;
  parsed.mirror_negate = entry->mirror_negate;
  return parsed;
}

}  // namespace

ParsedModel parseJobModel(const json& value, const ModelCatalog& catalog) {
  if (!value.is_object()) fail("model", "must be an object, got " + typeName(value));
  if (value.contains("bundled")) {
    for (const auto& item : value.items()) {
      if (item.key() != "bundled" && item.key() != "base")
        fail(child("model", item.key()),
             "not allowed with \"bundled\" (a bundled model's URDF, contacts and mirror map "
             "come from the catalog; only its base may be chosen)");
    }
    return parseBundledModel(Object(value, "model", {"bundled", "base"}), catalog);
  }
  if (!value.contains("urdf"))
    fail("model", "must give \"bundled\" (a bundled model's name) or \"urdf\" (URDF text)");
  return parseInlineModel(Object(value, "model",
                                 {"urdf", "base", "base_link", "gravity", "contacts", "mirror",
                                  "mirror_negate", "name", "coordinates", "actuated"}));
}

}  // namespace gaitopt::api
