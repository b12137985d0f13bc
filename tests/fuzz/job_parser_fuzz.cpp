// The job parser (api::parseJob, as POST /v1/jobs calls it) on any bytes: either a job whose
// problem and start fit each other, or an ApiError with one of the four documented codes.
// Anything else (another exception, a sanitizer report) is a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

const gaitopt::api::ModelCatalog* catalog = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  catalog = new gaitopt::api::ModelCatalog(gaitopt::api::ModelCatalog::load(GAITOPT_MODELS_DIR));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using gaitopt::fuzz::check;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const gaitopt::api::GaitJob job = gaitopt::api::parseJob(text, *catalog);
    check(job.model.model != nullptr, "a parsed job without a model");
    check(job.problem.model == job.model.model, "the problem is not on the job's model");
    check(job.start.V.rows() >= 2 && job.start.V.cols() == 2 * job.model.model->n_actuated,
          "the start's controls do not fit the model");
    check(job.stance == "left" || job.stance == "right", "stance " + job.stance);
  } catch (const gaitopt::api::ApiError& e) {
    gaitopt::fuzz::checkCode(
        e.code(), {"invalid_json", "invalid_job", "invalid_model", "unknown_model"}, "parseJob");
  }
  return 0;
}
