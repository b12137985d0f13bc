# api: the JSON-facing layer: the bundled-model catalog, the gait job (parsing and validation)
# and the result JSON; openapi.yaml describes both. Depends on core only.
find_package(nlohmann_json 3.11 REQUIRED)
add_library(gaitopt_api model_catalog.cpp json_fields.cpp gait_job.cpp result_json.cpp)
target_include_directories(gaitopt_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitopt_api PUBLIC gaitopt_core PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(gaitopt_api PRIVATE GAITOPT_SOURCE_MODELS_DIR="${GAITOPT_MODELS_DIR}")

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(model_catalog_test SOURCES model_catalog_test.cpp LIBS gaitopt_api)
  gaitopt_add_test(gait_job_test SOURCES gait_job_test.cpp
                   LIBS gaitopt_api nlohmann_json::nlohmann_json)
  target_compile_definitions(gait_job_test PRIVATE
                             GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  gaitopt_add_test(result_json_test SOURCES result_json_test.cpp
                   LIBS gaitopt_api nlohmann_json::nlohmann_json)
endif()
