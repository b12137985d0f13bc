# api: the user-facing layer: the bundled-model catalog, the gait job (parsing and validation),
# running a job (with a second thread for its flight phase when asked), and the result's
# documents (JSON, CSV, hand-written SVG figures: no plotting library in the stack);
# openapi.yaml describes the JSON and the HTTP API. Depends on core only.
find_package(nlohmann_json 3.11 REQUIRED)
# The OpenAPI document compiled in (gaitoptd serves it); regenerated when the YAML changes.
file(READ openapi.yaml GAITOPT_OPENAPI_YAML)
configure_file(openapi_document.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS openapi.yaml)
add_library(gaitopt_api model_catalog.cpp json_fields.cpp problem_fields.cpp gait_job.cpp job_model_json.cpp result_json.cpp
            model_json.cpp result_csv.cpp svg_plot.cpp step_figures.cpp step_drawings.cpp job_run.cpp
            token_file.cpp step_poses.cpp phase_thread.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp)
target_include_directories(gaitopt_api PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gaitopt_api PUBLIC gaitopt_core nlohmann_json::nlohmann_json
                      Threads::Threads)
target_compile_definitions(gaitopt_api PRIVATE GAITOPT_SOURCE_MODELS_DIR="${GAITOPT_MODELS_DIR}")

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(model_catalog_test SOURCES model_catalog_test.cpp LIBS gaitopt_api)
  gaitopt_add_test(gait_job_test SOURCES gait_job_test.cpp
                   LIBS gaitopt_api nlohmann_json::nlohmann_json)
  target_compile_definitions(gait_job_test PRIVATE
                             GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  gaitopt_add_test(result_json_test SOURCES result_json_test.cpp
                   LIBS gaitopt_api nlohmann_json::nlohmann_json)
  gaitopt_add_test(step_figures_test SOURCES step_figures_test.cpp LIBS gaitopt_api)
  gaitopt_add_test(job_run_test SOURCES job_run_test.cpp
                   LIBS gaitopt_api nlohmann_json::nlohmann_json)
  gaitopt_add_test(step_poses_test SOURCES step_poses_test.cpp
                   LIBS gaitopt_api nlohmann_json::nlohmann_json)
endif()
add_subdirectory(dds)
