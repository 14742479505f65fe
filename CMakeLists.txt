cmake_minimum_required(VERSION 3.22)
project(graspkit VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Grasp detection, hand-eye mapping and UR5 kinematics from one RGB-D image")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(GRASPKIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRASPKIT_BUILD_BENCH "Build the benchmarks" ON)
option(GRASPKIT_WITH_VISION "Build the OpenCV layers (data, vision) and the CLI" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(GRASPKIT_WITH_SIM "Build the MuJoCo simulation layer (graspkit::sim)" ON)
option(GRASPKIT_WITH_NETS "Build the LibTorch grasp detector (graspkit::nets) and its commands" ON)

# Every dependency is found once, here: imported targets are visible in this directory and all
# below it (src/, apps/, tests/, bench/), so no subdirectory needs its own find_package.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
if(GRASPKIT_WITH_VISION)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
endif()
set(GRASPKIT_HAS_SIM 0)
if(GRASPKIT_WITH_SIM)
  find_package(mujoco QUIET)
  find_package(OpenGL QUIET COMPONENTS EGL)
  if(mujoco_FOUND AND OpenGL_EGL_FOUND)
    include(cmake/graspkitMujocoIncludes.cmake)  # shared with the installed package config
    set(GRASPKIT_HAS_SIM 1)
  else()
    message(STATUS "graspkit: MuJoCo or EGL not found, graspkit::sim is not built")
  endif()
endif()
set(GRASPKIT_HAS_NETS 0)
if(GRASPKIT_WITH_VISION AND GRASPKIT_WITH_NETS)
  find_package(Torch REQUIRED)
  set(GRASPKIT_HAS_NETS 1)
endif()

# graspkit serve (issue 29): gRPC and protobuf from Debian (libgrpc++-dev, protobuf-compiler-grpc);
# the stubs are generated at build time. Without them the service is not built.
option(GRASPKIT_WITH_SERVE "Build graspkit serve, the gRPC service, and its clients" ON)
set(GRASPKIT_HAS_SERVE 0)
if(GRASPKIT_WITH_SERVE AND GRASPKIT_HAS_NETS)
  find_package(gRPC CONFIG QUIET)  # finds Protobuf too
  if(gRPC_FOUND AND TARGET protobuf::protoc AND TARGET gRPC::grpc_cpp_plugin)
    set(GRASPKIT_HAS_SERVE 1)
    find_program(GRASPKIT_GRPC_PYTHON_PLUGIN grpc_python_plugin)
  else()
    message(STATUS "graspkit: gRPC, protoc or grpc_cpp_plugin not found, graspkit serve is not built")
  endif()
endif()

add_compile_options($<$<CXX_COMPILER_ID:GNU,Clang>:-Wall$<SEMICOLON>-Wextra$<SEMICOLON>-Wpedantic>)

# libFuzzer targets (fuzz/, docs/reliability.md): clang only. Every library is then compiled with
# coverage instrumentation and ASan/UBSan, so configure a separate build folder for it
# (`make fuzz` uses build-fuzz).
option(GRASPKIT_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
set(GRASPKIT_HAS_FUZZ 0)
if(GRASPKIT_BUILD_FUZZ)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(GRASPKIT_HAS_FUZZ 1)
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
  else()
    message(STATUS "graspkit: fuzzing needs clang's libFuzzer, the compiler is ${CMAKE_CXX_COMPILER_ID}: fuzz targets skipped")
  endif()
endif()

add_subdirectory(src)
if(GRASPKIT_HAS_FUZZ)
  add_subdirectory(fuzz)
endif()
if(GRASPKIT_WITH_VISION)
  add_subdirectory(apps/graspkit)
endif()

if(GRASPKIT_HAS_SERVE AND GRASPKIT_GRPC_PYTHON_PLUGIN)
  add_subdirectory(clients/python)
endif()

if(GRASPKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRASPKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- install / export: find_package(graspkit) gives graspkit::core, graspkit::config, ...
install(DIRECTORY include/graspkit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT graspkitTargets NAMESPACE graspkit::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspkit)
configure_package_config_file(cmake/graspkitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/graspkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/graspkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/graspkitConfigVersion.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/graspkitMujocoIncludes.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspkit)
