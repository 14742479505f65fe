# Google Benchmark micro-benchmarks. Whole-solver comparisons live in `graspkit bench ...`.
find_package(benchmark REQUIRED)
file(GLOB GRASPKIT_BENCH_SOURCES CONFIGURE_DEPENDS *_bench.cpp)
if(GRASPKIT_BENCH_SOURCES)
  add_executable(graspkit_microbench ${GRASPKIT_BENCH_SOURCES})
  target_link_libraries(graspkit_microbench PRIVATE graspkit::core benchmark::benchmark benchmark::benchmark_main)
endif()
