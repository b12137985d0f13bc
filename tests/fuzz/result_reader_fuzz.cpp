// The readers of a result JSON (api/result_json.hpp's document) on any bytes: the CSV
// (resultCsv), the DDS samples (trajectorySamples), the stick-figure poses (stepPosesJson, for
// the five-link and the biped12 example jobs) and, when the bytes are a JSON object, its
// `solution` as a job's initial_guess (parseJob) and its `model` as a job's inline model, as a
// rerun reads them. Each either succeeds or throws the ApiError its header documents.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "api/dds/trajectory_samples.hpp"
#include "api/gait_job.hpp"
#include "api/model_catalog.hpp"
#include "api/result_csv.hpp"
#include "api/step_poses.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using gaitopt::api::ApiError;
using gaitopt::fuzz::checkCode;
using nlohmann::json;

const gaitopt::api::ModelCatalog* catalog = nullptr;
const json* five_link_spec = nullptr;  // examples/five_link_running.json
const json* biped12_spec = nullptr;    // examples/biped12_running.json
const gaitopt::api::GaitJob* five_link_job = nullptr;
const gaitopt::api::GaitJob* biped12_job = nullptr;

// A job's JSON, as parseJob reports it: a job, or one of its documented errors.
void parseJobChecked(const json& spec) {
  try {
    gaitopt::api::parseJob(spec.dump(), *catalog);
  } catch (const ApiError& e) {
    checkCode(e.code(), {"invalid_json", "invalid_job", "invalid_model", "unknown_model"},
              "parseJob");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  catalog = new gaitopt::api::ModelCatalog(gaitopt::api::ModelCatalog::load(GAITOPT_MODELS_DIR));
  const std::string examples = GAITOPT_EXAMPLES_DIR;
  five_link_spec =
      new json(json::parse(gaitopt::api::readTextFile(examples + "/five_link_running.json")));
  biped12_spec =
      new json(json::parse(gaitopt::api::readTextFile(examples + "/biped12_running.json")));
  five_link_job =
      new gaitopt::api::GaitJob(gaitopt::api::parseJob(five_link_spec->dump(), *catalog));
  biped12_job = new gaitopt::api::GaitJob(gaitopt::api::parseJob(biped12_spec->dump(), *catalog));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    gaitopt::api::resultCsv(text);
  } catch (const ApiError& e) {
    checkCode(e.code(), {"invalid_result"}, "resultCsv");
  }
  try {
    gaitopt::api::trajectorySamples("j0", text, 1.8e9);
  } catch (const ApiError& e) {
    checkCode(e.code(), {"invalid_result"}, "trajectorySamples");
  }
  for (const gaitopt::api::GaitJob* job : {five_link_job, biped12_job}) {
    try {
      gaitopt::api::stepPosesJson(*job, text);
    } catch (const ApiError& e) {
      checkCode(e.code(), {"invalid_result"}, "stepPosesJson");
    }
  }

  const json result = json::parse(text, nullptr, false);
  if (!result.is_object()) return 0;
  // The warm start: the result's solution (or the object itself) as the examples' guess.
  const json& guess = result.contains("solution") ? result["solution"] : result;
  for (const json* example : {five_link_spec, biped12_spec}) {
    json spec = *example;
    spec["initial_guess"] = guess;
    parseJobChecked(spec);
  }
  // The rerun: the result's model as an inline model, at its own stride and period.
  if (result.contains("model") && result.contains("gait") && result["gait"].is_object()) {
    json spec = {{"model", result["model"]}, {"gait", json::object()}};
    for (const char* key : {"stride", "period", "stance"})
      if (result["gait"].contains(key)) spec["gait"][key] = result["gait"][key];
    if (result.contains("solution")) spec["initial_guess"] = result["solution"];
    parseJobChecked(spec);
  }
  return 0;
}
