#include "api/model_json.hpp"

#include "api/gait_job.hpp"

namespace gaitopt::api {
namespace {

nlohmann::json vector3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json describeModel(const ModelCatalog& catalog, const BundledModel& entry) {
  const auto model = catalog.build(entry, entry.bases.front());
  nlohmann::json out;
  out["name"] = entry.name;
  out["description"] = entry.description;
  out["base"] = baseName(entry.bases.front());
  nlohmann::json bases = nlohmann::json::array();
  for (const FloatingBase b : entry.bases) bases.push_back(baseName(b));
  out["bases"] = bases;
  out["base_link"] = model->base_link;
  out["mass_kg"] = model->total_mass;
  out["coordinates"] = model->coordinate_names;
  out["actuated"] = std::vector<std::string>(model->coordinate_names.begin(),
                                             model->coordinate_names.begin() + model->n_actuated);
  out["contacts"] = {
      {"left", {{"link", entry.left_foot.link}, {"point", vector3(entry.left_foot.point_L)}}},
      {"right", {{"link", entry.right_foot.link}, {"point", vector3(entry.right_foot.point_L)}}}};
  nlohmann::json mirror = nlohmann::json::array();
  for (const auto& [l, r] : entry.mirror) mirror.push_back({l, r});
  out["mirror"] = mirror;
  out["mirror_negate"] = entry.mirror_negate;
  out["gravity"] = vector3(model->gravity_W);
  return out;
}

}  // namespace gaitopt::api
