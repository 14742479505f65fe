# Google Benchmark micro-benchmarks. Whole-solver comparisons live in `graspkit bench ...`.
find_package(benchmark REQUIRED)
add_executable(graspkit_microbench geometry_bench.cpp ik_speedup_bench.cpp)
target_link_libraries(graspkit_microbench PRIVATE graspkit::core benchmark::benchmark benchmark::benchmark_main)

# The harness library behind `graspkit bench ik` (graspkit_bench, with the KDL baseline) is
# defined in graspkit_bench.cmake, which apps/graspkit/CMakeLists.txt includes.
