// The bundled models: models/catalog.json names each URDF with the floating bases it runs on
// (the default first), its two point feet and its left/right mirror map of joints.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "api/api_error.hpp"
#include "core/model/model.hpp"

namespace gaitopt::api {

struct BundledModel {
  std::string name;
  std::string description;
  std::string urdf_file;            // path of the URDF, absolute
  std::vector<FloatingBase> bases;  // the bases it runs on, the default first
  ContactSpec left_foot;            // point in the link's frame [m]
  ContactSpec right_foot;
  std::vector<std::pair<std::string, std::string>> mirror;  // left joint -> right joint
  std::vector<std::string> mirror_negate;  // joints the reflection negates (docs/models.md)

  // The model options the catalog entry implies on `base` (both feet as contacts, default
  // gravity).
  ModelOptions options(FloatingBase base) const;
};

class ModelCatalog {
 public:
  // Reads DIR/catalog.json; throws ApiError naming the file and field on any problem.
  static ModelCatalog load(const std::string& models_dir);

  const std::vector<BundledModel>& models() const { return models_; }
  // The entry of that name, or nullptr.
  const BundledModel* find(const std::string& name) const;

  // The entry's URDF text and the Model built from it (throws ApiError, with the ModelError's
  // message, when the URDF does not build).
  std::string urdf(const BundledModel& entry) const;
  std::shared_ptr<const Model> build(const BundledModel& entry, FloatingBase base) const;

 private:
  std::vector<BundledModel> models_;
};

// The folder of the bundled models: $GAITOPT_MODELS_DIR if set, else the source tree's models/.
std::string defaultModelsDir();

// A Model from a URDF file (core/ parses text only; reading files is this layer's job).
// Throws ApiError: "not_found" for an unreadable file, "invalid_model" with the ModelError's
// message (its subject as the field) for a URDF that does not build.
std::shared_ptr<const Model> loadUrdfFile(const std::string& path, const ModelOptions& options);

// The whole text of a file; throws ApiError("not_found", path, ...) when it cannot be read.
std::string readTextFile(const std::string& path);

}  // namespace gaitopt::api
