# api: the JSON-facing layer (bundled model catalog now; job and result types, validation and
# openapi.yaml with the service issue). Depends on core only.
find_package(nlohmann_json 3.11 REQUIRED)
add_library(gaitopt_api model_catalog.cpp)
target_include_directories(gaitopt_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitopt_api PUBLIC gaitopt_core PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(gaitopt_api PRIVATE GAITOPT_SOURCE_MODELS_DIR="${GAITOPT_MODELS_DIR}")

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(model_catalog_test SOURCES model_catalog_test.cpp LIBS gaitopt_api)
endif()
