# server: gaitoptd, the HTTP/JSON job service. Depends on api (and through it on core) only.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library: its pkg-config flags must match how it was built
# (OpenSSL, zlib, brotli), or class layouts differ.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The web page's files, compiled in (web_assets.hpp): regenerated at build time when one
# changes. Only the files listed here are served.
set(GAITOPT_WEB_FILES index.html app.css favicon.svg app.js api.js dom.js jobs_view.js
    job_view.js gait_animation.js svg_figure.js)
list(TRANSFORM GAITOPT_WEB_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/ OUTPUT_VARIABLE web_paths)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp "-DFILES=${GAITOPT_WEB_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web_assets.cmake
  DEPENDS ${web_paths} embed_web_assets.cmake
  COMMENT "Embedding the web page (server/web/)"
  VERBATIM)

add_library(gaitopt_server job_record.cpp job_row.cpp job_store.cpp sqlite_statement.cpp
            sqlite_job_rows.cpp sqlite_job_store.cpp sqlite_job_runs.cpp postgres_connection.cpp
            postgres_job_rows.cpp postgres_job_store.cpp postgres_job_runs.cpp server_metrics.cpp job_executor.cpp solver_pool.cpp http_response.cpp job_json.cpp
            job_document_cache.cpp http_api.cpp http_connections.cpp http_jobs.cpp http_models.cpp http_web.cpp dds_publisher.cpp
            gaitopt_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_include_directories(gaitopt_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitopt_server PUBLIC gaitopt_api gaitopt_dds PkgConfig::HTTPLIB SQLite::SQLite3
                      PkgConfig::LIBPQ Threads::Threads)

add_executable(gaitoptd gaitoptd.cpp)
target_link_libraries(gaitoptd PRIVATE gaitopt_server CLI11::CLI11)

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(sqlite_job_store_test SOURCES sqlite_job_store_test.cpp LIBS gaitopt_server)
  gaitopt_add_test(job_store_test SOURCES job_store_test.cpp
                   LIBS gaitopt_server gaitopt_postgres_support)
  gaitopt_add_test(http_api_test SOURCES http_api_test.cpp LIBS gaitopt_server)
  gaitopt_add_test(job_document_cache_test SOURCES job_document_cache_test.cpp LIBS gaitopt_server)
  gaitopt_add_test(http_connections_test SOURCES http_connections_test.cpp LIBS gaitopt_server)
endif()
