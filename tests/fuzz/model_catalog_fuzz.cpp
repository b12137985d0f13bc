// The model catalog reader (api::ModelCatalog::load) on any bytes as catalog.json: a catalog,
// or an ApiError naming the file or field ("invalid_catalog"). load() reads only from a
// folder, so each input is written once to a temporary folder that also holds the bundled
// URDFs; every entry of an accepted catalog is then built on each of its bases, as the job
// parser and GET /v1/models do, which either gives a Model or an ApiError ("invalid_model",
// "not_found" for a URDF file that is not there).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "api/model_catalog.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using gaitopt::api::ApiError;
using gaitopt::fuzz::check;
using gaitopt::fuzz::checkCode;

std::filesystem::path* folder = nullptr;

void removeFolder() {
  if (folder != nullptr) std::filesystem::remove_all(*folder);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string dir =
      (std::filesystem::temp_directory_path() / "gaitopt-catalog-fuzz-XXXXXX").string();
  check(::mkdtemp(dir.data()) != nullptr, "cannot make a temporary folder");
  folder = new std::filesystem::path(dir);
  std::atexit(removeFolder);
  for (const auto& entry : std::filesystem::directory_iterator(GAITOPT_MODELS_DIR))
    if (entry.path().extension() == ".urdf")
      std::filesystem::copy_file(entry.path(), *folder / entry.path().filename());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(*folder / "catalog.json", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    check(static_cast<bool>(out), "cannot write catalog.json");
  }
  try {
    const auto catalog = gaitopt::api::ModelCatalog::load(folder->string());
    for (const gaitopt::api::BundledModel& m : catalog.models()) {
      check(catalog.find(m.name) != nullptr, "find() misses " + m.name);
      check(!m.bases.empty(), m.name + " without a base");
      for (const gaitopt::FloatingBase base : m.bases) {
        try {
          const auto model = catalog.build(m, base);
          check(model != nullptr && model->contacts.size() == 2, m.name + " without its feet");
        } catch (const ApiError& e) {
          checkCode(e.code(), {"invalid_model", "not_found"}, "ModelCatalog::build");
        }
      }
    }
  } catch (const ApiError& e) {
    checkCode(e.code(), {"invalid_catalog"}, "ModelCatalog::load");
  }
  return 0;
}
