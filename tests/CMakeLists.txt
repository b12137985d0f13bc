# Tests that span several algorithms or use an independent peer; the unit tests of each
# algorithm sit beside it in core/.
add_library(gaitopt_test_support STATIC support/test_models.cpp)
# A PostgreSQL server of each test's own (initdb, pg_ctl) for the store tests.
add_library(gaitopt_postgres_support STATIC support/postgres_server.cpp)
target_include_directories(gaitopt_postgres_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gaitopt_postgres_support PUBLIC PkgConfig::LIBPQ)
find_package(GTest REQUIRED)
target_link_libraries(gaitopt_test_support PUBLIC gaitopt_core GTest::gtest)
target_compile_definitions(gaitopt_test_support PUBLIC GAITOPT_MODELS_DIR="${GAITOPT_MODELS_DIR}")

# SUNDIALS CVODES behind a small Eigen wrapper, the independent integrator of the physics tests.
if(GAITOPT_BUILD_TESTS)
  find_package(SUNDIALS 6.4 REQUIRED)
  add_library(gaitopt_cvodes_support STATIC support/cvodes_integrator.cpp)
  target_include_directories(gaitopt_cvodes_support PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gaitopt_cvodes_support PUBLIC Eigen3::Eigen PRIVATE SUNDIALS::cvodes)
  gaitopt_add_test(physics_laws_test SOURCES physics_laws_test.cpp
                   LIBS gaitopt_test_support gaitopt_cvodes_support)
endif()

# MuJoCo loading the same URDFs: the independent peer of the cross-check test and the benchmarks.
if(GAITOPT_BUILD_TESTS OR GAITOPT_BUILD_BENCH)
  find_package(mujoco REQUIRED)
  add_library(gaitopt_mujoco_support STATIC support/mujoco_urdf.cpp)
  target_link_libraries(gaitopt_mujoco_support PUBLIC gaitopt_test_support mujoco::mujoco)
endif()
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(mujoco_crosscheck_test SOURCES mujoco_crosscheck_test.cpp
                   LIBS gaitopt_mujoco_support gaitopt_test_support mujoco::mujoco)
endif()

# The allocation count replaces malloc, which AddressSanitizer owns: under ASan the build leaves
# it out (the normal build runs it; scripts/test-sanitize.sh says so).
if(GAITOPT_BUILD_TESTS AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=[a-z,]*address")
  gaitopt_add_test(allocation_test SOURCES allocation_test.cpp LIBS gaitopt_test_support)
elseif(GAITOPT_BUILD_TESTS)
  message(STATUS "allocation_test left out: it replaces malloc, which AddressSanitizer owns")
endif()

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(mirror_symmetry_test SOURCES mirror_symmetry_test.cpp
                   LIBS gaitopt_api gaitopt_test_support)
endif()

if(GAITOPT_BUILD_TESTS)
  find_package(Threads REQUIRED)
  gaitopt_add_test(thread_safety_test SOURCES thread_safety_test.cpp
                   LIBS gaitopt_test_support Threads::Threads)
endif()

# The faithful example solved end to end with each minimiser (15-30 s each).
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(five_link_running_test SOURCES five_link_running_test.cpp
                   LIBS gaitopt_test_support)
endif()

# The 3D biped's net-work example end to end (about 2 minutes).
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(biped12_running_test SOURCES biped12_running_test.cpp
                   LIBS gaitopt_api gaitopt_test_support)
  target_compile_definitions(biped12_running_test
                             PRIVATE GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
endif()

# The planar base as the free base's special case (two solves, about a minute).
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(free_base_planar_test SOURCES free_base_planar_test.cpp
                   LIBS gaitopt_api gaitopt_test_support)
endif()

# The five-link runner across strides and periods from the default guess: make test runs the
# Subset (3 solves), make test-long all 13 (the binary itself).
if(GAITOPT_BUILD_TESTS)
  add_executable(five_link_grid_test five_link_grid_test.cpp)
  target_link_libraries(five_link_grid_test PRIVATE gaitopt_test_support GTest::gtest
                        GTest::gtest_main)
  target_compile_definitions(five_link_grid_test PRIVATE GAITOPT_MODELS_DIR="${GAITOPT_MODELS_DIR}")
  add_test(NAME five_link_grid_subset COMMAND five_link_grid_test --gtest_filter=Subset/*)
  set_tests_properties(five_link_grid_subset PROPERTIES TIMEOUT 900)
endif()

# Mesh refinement of the faithful problem: M = 25, 50, 100 (about a minute).
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(mesh_independence_test SOURCES mesh_independence_test.cpp
                   LIBS gaitopt_test_support)
endif()

# The physical example jobs end to end (parsed by api/, solved, sampled): ctest runs the
# five-link runner's (several minutes), make test-long the 3D biped's (the binary itself).
if(GAITOPT_BUILD_TESTS)
  add_executable(physical_example_test physical_example_test.cpp)
  target_link_libraries(physical_example_test PRIVATE gaitopt_api gaitopt_test_support
                        GTest::gtest GTest::gtest_main)
  target_compile_definitions(physical_example_test
                             PRIVATE GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                     GAITOPT_MODELS_DIR="${GAITOPT_MODELS_DIR}")
  add_test(NAME physical_example_five_link
           COMMAND physical_example_test --gtest_filter=Examples/PhysicalExample.*/FiveLink)
  set_tests_properties(physical_example_five_link PROPERTIES TIMEOUT 1500)
endif()

# gaitoptd end to end: the real server and solver in child processes, the store across kill -9
# and SIGTERM, every response against api/openapi.yaml, the gaitopt client commands. Debian's
# python3 with python3-jsonschema and python3-yaml (scripts/install-deps.sh), not whatever
# python3 comes first on PATH.
if(GAITOPT_BUILD_TESTS)
  find_program(GAITOPT_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
  add_test(NAME gaitoptd_service
           COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service/gaitoptd_service_test.py)
  set_tests_properties(gaitoptd_service PROPERTIES TIMEOUT 900 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;GAITOPT=$<TARGET_FILE:gaitopt>;OPENAPI=${PROJECT_SOURCE_DIR}/api/openapi.yaml;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/service;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
  # Hostile and careless requests: each its documented 4xx, none a 500 (seconds).
  add_test(NAME gaitoptd_bad_requests
           COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service/bad_requests_test.py)
  set_tests_properties(gaitoptd_bad_requests PROPERTIES TIMEOUT 300 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;GAITOPT=$<TARGET_FILE:gaitopt>;OPENAPI=${PROJECT_SOURCE_DIR}/api/openapi.yaml;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/service;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
  # A full disk and a read-only database: the test mounts its own small tmpfs, in a private
  # mount namespace (unshare -m, util-linux; root), so nothing outside the test sees it.
  add_test(NAME gaitoptd_storage_faults
           COMMAND unshare -m ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service/storage_faults_test.py)
  set_tests_properties(gaitoptd_storage_faults PROPERTIES TIMEOUT 600 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;GAITOPT=$<TARGET_FILE:gaitopt>;OPENAPI=${PROJECT_SOURCE_DIR}/api/openapi.yaml;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/service;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
  # The jobs on a PostgreSQL server the test starts itself (initdb, pg_ctl; as nobody when
  # root): real solves across kill -9 and a restart, a second server refused (about 30 s).
  add_test(NAME gaitoptd_postgres_store
           COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service/postgres_store_test.py)
  set_tests_properties(gaitoptd_postgres_store PROPERTIES TIMEOUT 600 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/service;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
  # Three gaitoptd sharing one PostgreSQL database: leases, takeovers, cancels across servers,
  # a database restart (about 1-2 minutes).
  add_test(NAME gaitoptd_several_servers
           COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service/several_servers_test.py)
  set_tests_properties(gaitoptd_several_servers PROPERTIES TIMEOUT 900 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;GAITOPT_LISTEN=$<TARGET_FILE:gaitopt-listen>;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/service;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
  # kill -9 at 10 random instants under a stream of 50 real jobs, DDS on (about 2 minutes;
  # GAITOPT_KILLS, GAITOPT_SEED from the environment; `make soak` runs 100 kills).
  add_test(NAME gaitoptd_random_kill
           COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/service/random_kill_test.py)
  set_tests_properties(gaitoptd_random_kill PROPERTIES TIMEOUT 600 ENVIRONMENT
      "GAITOPTD=$<TARGET_FILE:gaitoptd>;GAITOPT=$<TARGET_FILE:gaitopt>;WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/service;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
endif()

# The web page in headless Chromium (tests/browser/): about a minute, one real solve.
if(GAITOPT_BUILD_TESTS)
  add_subdirectory(browser)
endif()
