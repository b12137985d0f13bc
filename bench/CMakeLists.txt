# Google Benchmark programs: ns per call of the dynamics core beside MuJoCo on the same URDFs
# (dynamics_bench) and whole solves of the examples (solver_bench).
# Run them all with scripts/run-benchmarks.sh.
find_package(benchmark REQUIRED)
find_package(mujoco REQUIRED)
add_executable(dynamics_bench dynamics_bench.cpp)
target_link_libraries(dynamics_bench PRIVATE gaitopt_mujoco_support gaitopt_test_support
                                             benchmark::benchmark mujoco::mujoco)
target_compile_options(dynamics_bench PRIVATE -O3)

# Whole solves: the faithful example per minimiser, biped12, and the physical example jobs
# (one iteration each, seconds).
add_executable(solver_bench solver_bench.cpp)
target_link_libraries(solver_bench PRIVATE gaitopt_test_support gaitopt_api benchmark::benchmark)
target_compile_options(solver_bench PRIVATE -O3)
target_compile_definitions(solver_bench PRIVATE GAITOPT_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
