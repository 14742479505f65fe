find_package(GTest REQUIRED)
include(GoogleTest)
find_package(Threads REQUIRED)

# One test binary per layer keeps link time down; each file is one concept's tests.
function(graspkit_test_binary name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;ENV" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    GRASPKIT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRASPKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE Threads::Threads)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "${T_ENV}")
endfunction()

file(GLOB CORE_TESTS CONFIGURE_DEPENDS core/*_test.cpp core/kinematics/*_test.cpp)
graspkit_test_binary(core_tests SOURCES ${CORE_TESTS} LIBS graspkit::core graspkit::config)

if(GRASPKIT_WITH_VISION)
  file(GLOB DATA_TESTS CONFIGURE_DEPENDS data/*_test.cpp vision/*_test.cpp)
  graspkit_test_binary(data_vision_tests SOURCES ${DATA_TESTS} LIBS graspkit::data graspkit::vision)

  file(GLOB CLI_TESTS CONFIGURE_DEPENDS cli/*_test.cpp)
  graspkit_test_binary(cli_tests SOURCES ${CLI_TESTS} LIBS graspkit::data nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_tests PRIVATE GRASPKIT_EXE="$<TARGET_FILE:graspkit>")
  add_dependencies(cli_tests graspkit)
endif()

# The LibTorch grasp detector: ops against direct references, shapes, checkpoints, a tiny overfit.
if(GRASPKIT_WITH_VISION AND GRASPKIT_WITH_NETS)
  find_package(Torch REQUIRED)  # its imported targets are directory-scoped
  file(GLOB NETS_TESTS CONFIGURE_DEPENDS nets/*_test.cpp)
  # What the graspkit CLI sets with mallopt (apps/graspkit/main.cpp): keep freed memory, so that
  # training steps do not fault their activations in again.
  graspkit_test_binary(nets_tests SOURCES ${NETS_TESTS} LIBS graspkit::nets graspkit::data
    ENV "GLIBC_TUNABLES=glibc.malloc.trim_threshold=18446744073709551615:glibc.malloc.mmap_max=0:glibc.malloc.top_pad=268435456")
endif()

# A consumer project built against the installed package (OMPL's tests/cmake_export habit).
add_test(NAME cmake_export_consumer
  COMMAND ${CMAKE_COMMAND}
    -DGRASPKIT_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_export
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_export_work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.cmake)
set_tests_properties(cmake_export_consumer PROPERTIES TIMEOUT 600)

# The MuJoCo simulation layer (its assets-dependent tests skip when ../shared is absent).
if(TARGET graspkit::sim)
  file(GLOB SIM_TESTS CONFIGURE_DEPENDS sim/*_test.cpp)
  graspkit_test_binary(sim_tests SOURCES ${SIM_TESTS} LIBS graspkit::sim)
endif()
