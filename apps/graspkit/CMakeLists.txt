find_package(CLI11 REQUIRED)
file(GLOB GRASPKIT_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(graspkit ${GRASPKIT_CLI_SOURCES})
target_compile_definitions(graspkit PRIVATE GRASPKIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(graspkit PRIVATE graspkit::core graspkit::config graspkit::data graspkit::vision
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS graspkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
