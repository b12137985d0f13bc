# Google Benchmark programs: ns per call of the dynamics core beside MuJoCo on the same URDFs
# (run them all with scripts/run-benchmarks.sh).
find_package(benchmark REQUIRED)
find_package(mujoco REQUIRED)
add_executable(dynamics_bench dynamics_bench.cpp)
target_link_libraries(dynamics_bench PRIVATE gaitopt_mujoco_support gaitopt_test_support
                                             benchmark::benchmark mujoco::mujoco)
target_compile_options(dynamics_bench PRIVATE -O3)
