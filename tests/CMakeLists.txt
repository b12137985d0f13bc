# Tests that span several algorithms or use an independent peer; the unit tests of each
# algorithm sit beside it in core/.
add_library(gaitopt_test_support STATIC support/test_models.cpp)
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

if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(allocation_test SOURCES allocation_test.cpp LIBS gaitopt_test_support)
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

# The faithful example solved end to end with each minimiser (minutes, not seconds).
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(five_link_running_test SOURCES five_link_running_test.cpp
                   LIBS gaitopt_test_support)
endif()

# The physical example job end to end (parsed by api/, solved, sampled; several minutes).
if(GAITOPT_BUILD_TESTS)
  gaitopt_add_test(physical_example_test SOURCES physical_example_test.cpp
                   LIBS gaitopt_api gaitopt_test_support)
  target_compile_definitions(physical_example_test
                             PRIVATE GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
endif()
