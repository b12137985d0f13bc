#include "api/model_catalog.hpp"

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "api/json_fields.hpp"
#include "core/model/urdf_parser.hpp"

namespace gaitopt::api {
namespace {

using nlohmann::json;

const json& member(const json& object, const std::string& key, const std::string& path) {
  if (!object.is_object() || !object.contains(key)) {
    throw ApiError("invalid_catalog", path + "." + key,
                   "catalog entry lacks '" + path + "." + key + "'");
  }
  return object.at(key);
}

std::string stringMember(const json& object, const std::string& key, const std::string& path) {
  const json& v = member(object, key, path);
  if (!v.is_string()) {
    throw ApiError("invalid_catalog", path + "." + key,
                   "'" + path + "." + key + "' must be a string");
  }
  return v.get<std::string>();
}

ContactSpec contact(const json& contacts, const std::string& side, const std::string& path) {
  const json& c = member(contacts, side, path);
  const std::string where = path + "." + side;
  const json& point = member(c, "point", where);
  if (!point.is_array() || point.size() != 3 ||
      !std::all_of(point.begin(), point.end(), [](const json& v) { return v.is_number(); })) {
    throw ApiError("invalid_catalog", where + ".point",
                   "'" + where + ".point' must be 3 numbers [m]");
  }
  return {stringMember(c, "name", where), stringMember(c, "link", where),
          Eigen::Vector3d(point[0].get<double>(), point[1].get<double>(), point[2].get<double>())};
}

}  // namespace

ModelOptions BundledModel::options(FloatingBase base) const {
  ModelOptions o;
  o.base = base;
  o.contacts = {left_foot, right_foot};
  return o;
}

ModelCatalog ModelCatalog::load(const std::string& models_dir) {
  const std::string path = models_dir + "/catalog.json";
  const std::string text = readTextFile(path);
  json doc;
  try {
    // Strict, as a job is read: 1e400, a key twice or text that is not UTF-8 is an error
    // naming where it is, never an exception of the JSON library escaping.
    doc = json_fields::parseDocument(text, path);
  } catch (const ApiError& e) {
    throw ApiError("invalid_catalog", path, path + ": " + e.what());
  }
  if (!doc.is_object()) throw ApiError("invalid_catalog", path, path + " must hold an object");
  ModelCatalog catalog;
  for (const auto& [name, entry] : doc.items()) {
    BundledModel m;
    m.name = name;
    m.description = stringMember(entry, "description", name);
    m.urdf_file = models_dir + "/" + stringMember(entry, "urdf", name);
    const json& bases = member(entry, "bases", name);
    if (!bases.is_array() || bases.empty())
      throw ApiError("invalid_catalog", name + ".bases",
                     "'" + name + ".bases' must list \"planar\" and/or \"free\"");
    for (const json& b : bases) {
      if (b != "planar" && b != "free")
        throw ApiError("invalid_catalog", name + ".bases",
                       "'" + name + ".bases' may hold only \"planar\" and \"free\"");
      m.bases.push_back(b == "planar" ? FloatingBase::kPlanar : FloatingBase::kFree);
    }
    const json& contacts = member(entry, "contacts", name);
    m.left_foot = contact(contacts, "left", name + ".contacts");
    m.right_foot = contact(contacts, "right", name + ".contacts");
    const json& mirror = member(entry, "mirror", name);
    for (const auto& [left, right] : mirror.items()) {
      if (!right.is_string()) {
        throw ApiError("invalid_catalog", name + ".mirror." + left,
                       "mirror entries must be joint names");
      }
      m.mirror.emplace_back(left, right.get<std::string>());
    }
    if (entry.contains("mirror_negate")) {
      const json& negate = entry.at("mirror_negate");
      if (!negate.is_array() ||
          !std::all_of(negate.begin(), negate.end(), [](const json& v) { return v.is_string(); }))
        throw ApiError("invalid_catalog", name + ".mirror_negate",
                       "'" + name + ".mirror_negate' must be a list of joint names");
      m.mirror_negate = negate.get<std::vector<std::string>>();
    }
    catalog.models_.push_back(std::move(m));
  }
  return catalog;
}

const BundledModel* ModelCatalog::find(const std::string& name) const {
  for (const BundledModel& m : models_) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string ModelCatalog::urdf(const BundledModel& entry) const {
  return readTextFile(entry.urdf_file);
}

std::shared_ptr<const Model> ModelCatalog::build(const BundledModel& entry,
                                                 FloatingBase base) const {
  try {
    return parseUrdf(urdf(entry), entry.options(base));
  } catch (const ModelError& e) {
    throw ApiError("invalid_model", entry.name, "bundled model '" + entry.name + "': " + e.what());
  }
}

std::shared_ptr<const Model> loadUrdfFile(const std::string& path, const ModelOptions& options) {
  const std::string urdf = readTextFile(path);
  try {
    return parseUrdf(urdf, options);
  } catch (const ModelError& e) {
    throw ApiError("invalid_model", e.subject(), path + ": " + e.what());
  }
}

std::string defaultModelsDir() {
  const char* dir = std::getenv("GAITOPT_MODELS_DIR");
  return dir != nullptr && *dir != '\0' ? std::string(dir) : std::string(GAITOPT_SOURCE_MODELS_DIR);
}

std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ApiError("not_found", path, "cannot read file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace gaitopt::api
