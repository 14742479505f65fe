# graspkit_bench: the whole-solver benchmark harnesses behind `graspkit bench ...` (ik_bench.h),
# a static library of this tree, neither installed nor exported. Included from
# apps/graspkit/CMakeLists.txt, its one user, so that it is built whether or not
# GRASPKIT_BUILD_BENCH adds this folder (the Google Benchmark micro-benchmarks).

# KDL's Newton-Raphson IK, the baseline of `graspkit bench ik` (issue 3). The only KDL user:
# graspkit::core stays Eigen-only. Debian's orocos_kdl config gives variables, not targets.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  add_library(graspkit_bench_kdl STATIC ${CMAKE_CURRENT_LIST_DIR}/kdl_ik.cpp)
  target_include_directories(graspkit_bench_kdl PUBLIC ${CMAKE_CURRENT_LIST_DIR}
                             PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(graspkit_bench_kdl PUBLIC graspkit::core PRIVATE ${orocos_kdl_LIBRARIES})
else()
  message(STATUS "graspkit: orocos_kdl not found, `graspkit bench ik` runs without the KDL solvers")
endif()

add_library(graspkit_bench STATIC ${CMAKE_CURRENT_LIST_DIR}/ik_bench.cpp)
target_include_directories(graspkit_bench PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(graspkit_bench PUBLIC graspkit::core nlohmann_json::nlohmann_json PRIVATE graspkit::vision)
if(TARGET graspkit_bench_kdl)
  target_link_libraries(graspkit_bench PRIVATE graspkit_bench_kdl)
  target_compile_definitions(graspkit_bench PRIVATE GRASPKIT_HAS_KDL=1)
endif()
