find_package(CLI11 REQUIRED)
file(GLOB GRASPKIT_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(graspkit ${GRASPKIT_CLI_SOURCES})
target_compile_definitions(graspkit PRIVATE GRASPKIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(graspkit PRIVATE graspkit::core graspkit::config graspkit::data graspkit::vision
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
# The `sim` commands (cmd_sim.cpp) when the MuJoCo layer is built.
if(TARGET graspkit::sim)
  target_link_libraries(graspkit PRIVATE graspkit::sim)
  target_compile_definitions(graspkit PRIVATE GRASPKIT_HAVE_SIM=1)
endif()
# `graspkit bench ik` compares against KDL through bench/kdl_ik.h (graspkit_bench_kdl, defined in
# bench/ when orocos_kdl is found; the generator expressions test for it once all is configured).
target_link_libraries(graspkit PRIVATE $<TARGET_NAME_IF_EXISTS:graspkit_bench_kdl>)
target_compile_definitions(graspkit PRIVATE $<$<TARGET_EXISTS:graspkit_bench_kdl>:GRASPKIT_HAVE_KDL=1>)
install(TARGETS graspkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The detector commands (cmd_nets.cpp: train, eval, detect, bench detect). Without the nets layer
# they are still registered and say how to enable them. The default model is looked up next to
# an installed executable (share/graspkit/models) and then in this source tree (models/).
if(GRASPKIT_WITH_NETS)
  find_package(Torch REQUIRED)  # its imported targets are directory-scoped
  target_link_libraries(graspkit PRIVATE graspkit::nets)
  target_compile_definitions(graspkit PRIVATE GRASPKIT_HAS_NETS GRASPKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  install(FILES ${PROJECT_SOURCE_DIR}/models/default.pt DESTINATION ${CMAKE_INSTALL_DATADIR}/graspkit/models OPTIONAL)
endif()
