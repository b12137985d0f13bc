// gaitopt-models: prints the bundled models (coordinates, contacts, mirror maps, masses).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"

namespace {

void print(const gaitopt::api::ModelCatalog& catalog, const gaitopt::api::BundledModel& entry) {
  const auto model = catalog.build(entry, entry.bases.front());
  std::printf("%s: %s\n", entry.name.c_str(), entry.description.c_str());
  std::printf("  urdf         %s\n", entry.urdf_file.c_str());
  std::string bases;
  for (const gaitopt::FloatingBase b : entry.bases)
    bases += (bases.empty() ? "" : ", ") + std::string(gaitopt::api::baseName(b));
  std::printf("  bases        %s (the first is the default; base link %s)\n", bases.c_str(),
              model->base_link.c_str());
  std::printf("  mass         %.3f kg\n", model->total_mass);
  std::printf("  coordinates ");
  for (int i = 0; i < model->nq; ++i) {
    std::printf(" %s%s", model->coordinate_names[i].c_str(),
                i + 1 == model->n_actuated ? " |" : "");
  }
  std::printf("\n");
  for (const gaitopt::ContactSpec* foot : {&entry.left_foot, &entry.right_foot}) {
    std::printf("  contact      %s on %s at (%g, %g, %g) m\n", foot->name.c_str(),
                foot->link.c_str(), foot->point_L.x(), foot->point_L.y(), foot->point_L.z());
  }
  std::printf("  mirror      ");
  for (const auto& [left, right] : entry.mirror)
    std::printf(" %s<->%s", left.c_str(), right.c_str());
  for (const std::string& joint : entry.mirror_negate) std::printf(" -%s", joint.c_str());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Prints gaitopt's bundled robot models: coordinates (actuated | base), contacts, "
      "mirror maps and masses."};
  std::string models_dir = gaitopt::api::defaultModelsDir();
  std::vector<std::string> names;
  app.add_option("--models-dir", models_dir, "folder of catalog.json and the URDFs")
      ->envname("GAITOPT_MODELS_DIR")
      ->capture_default_str();
  app.add_option("names", names, "models to print (default: all)");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto catalog = gaitopt::api::ModelCatalog::load(models_dir);
    if (names.empty()) {
      for (const auto& entry : catalog.models()) print(catalog, entry);
    }
    for (const std::string& name : names) {
      const auto* entry = catalog.find(name);
      if (entry == nullptr) {
        std::cerr << "gaitopt-models: no bundled model '" << name << "'\n";
        return 2;
      }
      print(catalog, *entry);
    }
  } catch (const gaitopt::api::ApiError& e) {
    std::cerr << "gaitopt-models: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
