find_package(CLI11 REQUIRED)
# Flag parsing, one library call, printing (docs/architecture.md).
add_executable(graspkit main.cpp io.cpp cmd_bench.cpp cmd_bench_ik.cpp cmd_calibrate.cpp cmd_calibrate_hand_eye.cpp cmd_compare.cpp
               cmd_dataset.cpp cmd_demo.cpp cmd_detect.cpp cmd_eval.cpp cmd_ik.cpp cmd_nets.cpp cmd_pose.cpp cmd_sim.cpp cmd_synth.cpp
               cmd_train.cpp)
target_compile_definitions(graspkit PRIVATE GRASPKIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(graspkit PRIVATE graspkit::core graspkit::config graspkit::data graspkit::vision
                      graspkit::calibration graspkit::motion graspkit::pipeline
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
# The `sim` commands (cmd_sim.cpp) when the MuJoCo layer is built.
if(TARGET graspkit::sim)
  target_sources(graspkit PRIVATE cmd_sim_trials.cpp cmd_sim_clutter.cpp cmd_sim_calibration.cpp)
  target_link_libraries(graspkit PRIVATE graspkit::sim graspkit::sim_bridge graspkit::synth graspkit::calibration_study
                        graspkit::benchmarks)
  target_compile_definitions(graspkit PRIVATE GRASPKIT_HAS_SIM=1)
endif()
# `graspkit bench ik` runs the harness of bench/ik_bench.h (graspkit_bench, with the KDL baseline
# when orocos_kdl is found), defined here whether or not GRASPKIT_BUILD_BENCH adds bench/.
include(${PROJECT_SOURCE_DIR}/bench/graspkit_bench.cmake)
target_link_libraries(graspkit PRIVATE graspkit_bench)
install(TARGETS graspkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The detector commands (train, eval, detect, compare, bench detect). Without the nets layer they
# are still registered and say how to enable them. The shipped model is installed where
# nets::DefaultModelSearch looks for it (share/graspkit/models beside bin/).
if(GRASPKIT_HAS_NETS)
  target_link_libraries(graspkit PRIVATE graspkit::nets)
  target_compile_definitions(graspkit PRIVATE GRASPKIT_HAS_NETS)
  install(FILES ${PROJECT_SOURCE_DIR}/models/default.pt DESTINATION ${CMAKE_INSTALL_DATADIR}/graspkit/models OPTIONAL)
endif()
