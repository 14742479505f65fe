# Google Benchmark micro-benchmarks. Whole-solver comparisons live in `graspkit bench ...`.
find_package(benchmark REQUIRED)
file(GLOB GRASPKIT_BENCH_SOURCES CONFIGURE_DEPENDS *_bench.cpp)
if(GRASPKIT_BENCH_SOURCES)
  add_executable(graspkit_microbench ${GRASPKIT_BENCH_SOURCES})
  target_link_libraries(graspkit_microbench PRIVATE graspkit::core benchmark::benchmark benchmark::benchmark_main)
endif()

# KDL's Newton-Raphson IK, the baseline of `graspkit bench ik` (issue 3). The only KDL user:
# graspkit::core stays Eigen-only. Debian's orocos_kdl config gives variables, not targets.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  add_library(graspkit_bench_kdl STATIC kdl_ik.cpp)
  target_include_directories(graspkit_bench_kdl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                             PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(graspkit_bench_kdl PUBLIC graspkit::core PRIVATE ${orocos_kdl_LIBRARIES})
else()
  message(STATUS "graspkit: orocos_kdl not found, `graspkit bench ik` runs without the KDL solvers")
endif()
