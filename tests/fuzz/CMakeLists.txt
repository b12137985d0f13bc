# Fuzz targets (tests/fuzz/*_fuzz.cpp, docs/reliability.md): each defines LLVMFuzzerTestOneInput.
# With GAITOPT_FUZZ (clang) they link libFuzzer's main; scripts/fuzz.sh runs them. Otherwise
# they link replay_main.cpp and ctest feeds them their seed corpus (corpus/<target>/) and every
# input a fuzzer once crashed on (regressions/<target>/).
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${fuzz_sources})
  get_filename_component(name ${source} NAME_WE)
  if(GAITOPT_FUZZ)
    add_executable(${name} ${source})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${source} replay_main.cpp)
    add_test(NAME ${name}_replay
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(${name}_replay PROPERTIES TIMEOUT 120)
  endif()
  target_compile_definitions(${name} PRIVATE GAITOPT_MODELS_DIR="${GAITOPT_MODELS_DIR}"
                             GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
endforeach()

target_link_libraries(job_parser_fuzz PRIVATE gaitopt_api)
target_link_libraries(urdf_loader_fuzz PRIVATE gaitopt_core urdfdom::urdfdom_model)
target_link_libraries(result_reader_fuzz PRIVATE gaitopt_api gaitopt_dds)
target_link_libraries(model_catalog_fuzz PRIVATE gaitopt_api)
target_link_libraries(http_request_fuzz PRIVATE gaitopt_server)
