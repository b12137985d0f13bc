cmake_minimum_required(VERSION 3.25)
project(gaitopt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

option(GAITOPT_BUILD_TESTS "Build the GoogleTest suites" ON)
# The building machine's vector instructions (AVX2) roughly halve the time of the
# differentiated passes; turn off for binaries that run on other machines (container images,
# packages). AVX-512 is left out: it measured no faster here, and g++ 12 raises false
# -Wmaybe-uninitialized warnings from its AVX-512 intrinsics inlined into Eigen's products.
option(GAITOPT_NATIVE "Optimise for the building machine's CPU (-march=native)" ON)
if(GAITOPT_NATIVE)
  add_compile_options(-march=native -mno-avx512f)
endif()
option(GAITOPT_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer targets (tests/fuzz/, scripts/fuzz.sh; clang only): everything is compiled with
# ASan, UBSan and libFuzzer's coverage so the fuzzed paths through our libraries are watched
# and steer the fuzzer. Off: the same targets build as corpus replays that ctest runs.
option(GAITOPT_FUZZ "Build the libFuzzer targets (clang) and instrument every target" OFF)
if(GAITOPT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GAITOPT_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # Every UBSan report aborts, so the fuzzer counts it as a crash.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fsanitize=fuzzer-no-link -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
# libpq: the PostgreSQL store (server/) and the tests' own PostgreSQL server (tests/support).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

# Bundled models, found by tests and benchmarks without a working-directory convention.
set(GAITOPT_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

if(GAITOPT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test binary per source test file, registered test by test with ctest.
  function(gaitopt_add_test name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE GAITOPT_MODELS_DIR="${GAITOPT_MODELS_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)
  endfunction()
endif()

# First: the unit tests in core/ and the benchmarks use its support library.
if(GAITOPT_BUILD_TESTS OR GAITOPT_BUILD_BENCH)
  add_subdirectory(tests)
endif()
add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(clients)
if(GAITOPT_BUILD_TESTS)
  add_subdirectory(tests/dds)  # after server/ and clients/: it uses their targets
endif()
if(GAITOPT_BUILD_TESTS OR GAITOPT_FUZZ)
  add_subdirectory(tests/fuzz)  # after server/: the HTTP target mounts its API
endif()
if(GAITOPT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# What an installation (the container image, a package) holds: the programs, the bundled models
# and the example jobs. GAITOPT_MODELS_DIR points the programs at the installed models.
include(GNUInstallDirs)
install(TARGETS gaitoptd gaitopt gaitopt-listen gaitopt-play gaitopt-models
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gaitopt/models)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gaitopt/examples)
