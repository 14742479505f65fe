find_package(CLI11 REQUIRED)
# `bench ik` and `ik` use the harness of bench/ik_bench.h (graspkit_bench, with the KDL baseline
# when orocos_kdl is found), defined here whether or not GRASPKIT_BUILD_BENCH adds bench/.
include(${PROJECT_SOURCE_DIR}/bench/graspkit_bench.cmake)

# What graspkit and graspkit-lab share: commands.h's helpers and checks, the detector flags, and
# the commands both register (train, eval, detect; the lab's with more options). A command file is
# compiled only with its layer; without it, not_built.cpp registers the command as "not built".
add_library(graspkit_cli STATIC io.cpp not_built.cpp cmd_bench_ik.cpp)
target_include_directories(graspkit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(graspkit_cli PUBLIC GRASPKIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(graspkit_cli PUBLIC graspkit::core graspkit::config graspkit::data graspkit::vision
                      graspkit::calibration graspkit::motion graspkit::pipeline graspkit_bench
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET graspkit::sim)
  target_link_libraries(graspkit_cli PUBLIC graspkit::sim graspkit::sim_bridge graspkit::synth graspkit::calibration_study
                        graspkit::benchmarks)
  target_sources(graspkit_cli PRIVATE cmd_sim.cpp cmd_sim_trials.cpp cmd_sim_clutter.cpp cmd_sim_calibration.cpp)
  target_compile_definitions(graspkit_cli PUBLIC GRASPKIT_HAS_SIM=1)
endif()
if(GRASPKIT_HAS_NETS)
  target_link_libraries(graspkit_cli PUBLIC graspkit::nets)
  target_sources(graspkit_cli PRIVATE nets_flags.cpp cmd_detect.cpp cmd_eval.cpp cmd_train.cpp)
  target_compile_definitions(graspkit_cli PUBLIC GRASPKIT_HAS_NETS)
endif()
# serve and detect-remote (issue 29), and the lab's bench serve.
if(GRASPKIT_HAS_SERVE)
  target_link_libraries(graspkit_cli PUBLIC graspkit::serve)
  target_compile_definitions(graspkit_cli PUBLIC GRASPKIT_HAS_SERVE)
endif()

# The product: flag parsing, one library call, printing (docs/architecture.md).
add_executable(graspkit main.cpp cmd_calibrate.cpp cmd_dataset.cpp cmd_demo.cpp cmd_ik.cpp cmd_pose.cpp)
target_link_libraries(graspkit PRIVATE graspkit_cli)
if(TARGET graspkit::sim)
  target_sources(graspkit PRIVATE cmd_synth.cpp)
endif()
if(GRASPKIT_HAS_SERVE)
  target_sources(graspkit PRIVATE cmd_serve.cpp cmd_detect_remote.cpp)
endif()
install(TARGETS graspkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The shipped model goes where nets::DefaultModelSearch looks for it (share/graspkit/models beside bin/).
if(GRASPKIT_HAS_NETS)
  install(FILES ${PROJECT_SOURCE_DIR}/models/default.pt DESTINATION ${CMAKE_INSTALL_DATADIR}/graspkit/models OPTIONAL)
endif()

add_subdirectory(${PROJECT_SOURCE_DIR}/apps/graspkit-lab ${CMAKE_CURRENT_BINARY_DIR}/../graspkit-lab)
