# clients: command-line programs. Depend on api (and through it on core) only.
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
add_executable(gaitopt-models gaitopt_models.cpp)
target_link_libraries(gaitopt-models PRIVATE gaitopt_api CLI11::CLI11)

find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # see server/CMakeLists.txt
add_executable(gaitopt gaitopt.cpp remote_commands.cpp)
target_link_libraries(gaitopt PRIVATE gaitopt_api CLI11::CLI11 Threads::Threads
                      PkgConfig::HTTPLIB)

if(GAITOPT_BUILD_TESTS)
  # The CLI on bad input: exit 2 and the job's field on stderr (no solve runs).
  foreach(case
      bad_stride:gait.stride
      unknown_key:solver.nodez
      unknown_link:model.contacts.left.link
      bad_json:JSON
      missing_file:cannot\ read)
    string(REPLACE ":" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 expected)
    add_test(NAME gaitopt_solve_${name}
             COMMAND ${CMAKE_COMMAND} -DGAITOPT=$<TARGET_FILE:gaitopt>
                     -DJOB=${CMAKE_CURRENT_SOURCE_DIR}/testdata/${name}.json
                     -DEXPECTED=${expected} -P ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_job.cmake)
  endforeach()
endif()

# DDS clients: gaitopt-listen and the controller-side example gaitopt-play.
add_library(gaitopt_dds_clients STATIC trajectory_subscription.cpp trajectory_player.cpp)
target_include_directories(gaitopt_dds_clients PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitopt_dds_clients PUBLIC gaitopt_dds CLI11::CLI11)
add_executable(gaitopt-listen gaitopt_listen.cpp)
target_link_libraries(gaitopt-listen PRIVATE gaitopt_dds_clients CLI11::CLI11)
add_executable(gaitopt-play gaitopt_play.cpp)
target_link_libraries(gaitopt-play PRIVATE gaitopt_dds_clients CLI11::CLI11 Threads::Threads)
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(trajectory_player_test SOURCES trajectory_player_test.cpp
                   LIBS gaitopt_dds_clients)
endif()
