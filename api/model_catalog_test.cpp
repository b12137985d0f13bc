#include "api/model_catalog.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

namespace gaitopt::api {
namespace {

TEST(ModelCatalog, BundledModelsBuildWithTheirFeetAndMirrorMaps) {
  const ModelCatalog catalog = ModelCatalog::load(GAITOPT_MODELS_DIR);
  ASSERT_EQ(catalog.models().size(), 2u);
  for (const BundledModel& entry : catalog.models()) {
    const auto model = catalog.build(entry, entry.bases.front());
    EXPECT_EQ(model->name, entry.name);
    EXPECT_GE(model->contactIndex(entry.left_foot.name), 0);
    EXPECT_GE(model->contactIndex(entry.right_foot.name), 0);
    // The mirror map pairs every actuated joint exactly once.
    std::set<std::string> seen;
    for (const auto& [left, right] : entry.mirror) {
      for (const std::string& joint : {left, right}) {
        const int i = model->requireCoordinateIndex(joint);
        EXPECT_LT(i, model->n_actuated) << joint;
        EXPECT_TRUE(seen.insert(joint).second) << joint << " mirrored twice";
      }
    }
    EXPECT_EQ(static_cast<int>(seen.size()), model->n_actuated) << entry.name;
  }
  EXPECT_EQ(catalog.find("five_link_runner")->bases,
            (std::vector<FloatingBase>{FloatingBase::kPlanar, FloatingBase::kFree}));
  EXPECT_EQ(catalog.find("biped12")->bases, std::vector<FloatingBase>{FloatingBase::kFree});
  EXPECT_EQ(catalog.find("quadruped"), nullptr);
}

// A broken catalog names the file or field.
TEST(ModelCatalog, BrokenCatalogNamesTheProblem) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "catalog_test";
  std::filesystem::create_directories(dir);
  auto expectError = [&](const std::string& text, const std::string& field) {
    std::ofstream(dir / "catalog.json") << text;
    try {
      ModelCatalog::load(dir.string());
      FAIL() << "no error for " << text;
    } catch (const ApiError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  expectError("{", (dir / "catalog.json").string());
  expectError(R"({"m": {"description": "d", "urdf": "m.urdf", "bases": ["wheeled"]}})", "m.bases");
  expectError(R"({"m": {"description": "d", "urdf": "m.urdf", "bases": []}})", "m.bases");
  expectError(
      R"({"m": {"description": "d", "urdf": "m.urdf", "bases": ["planar"], "contacts": {}}})",
      "m.contacts.left");
  std::filesystem::remove_all(dir);
  try {
    ModelCatalog::load(dir.string());
    FAIL() << "no error for a missing catalog";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "not_found");
  }
}

TEST(LoadUrdfFile, ReadsFilesAndNamesProblems) {
  const auto model = loadUrdfFile(std::string(GAITOPT_MODELS_DIR) + "/five_link_runner.urdf", {});
  EXPECT_EQ(model->nq, 7);
  try {
    loadUrdfFile("/nonexistent/robot.urdf", {});
    FAIL() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "not_found");
    EXPECT_EQ(e.field(), "/nonexistent/robot.urdf");
  }
  ModelOptions options;
  options.contacts = {{"foot", "hand", Eigen::Vector3d::Zero()}};
  try {
    loadUrdfFile(std::string(GAITOPT_MODELS_DIR) + "/five_link_runner.urdf", options);
    FAIL() << "no error";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "invalid_model");
    EXPECT_EQ(e.field(), "hand");
  }
}

}  // namespace
}  // namespace gaitopt::api
