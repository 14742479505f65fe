# libFuzzer targets (docs/reliability.md). Added by the top-level GRASPKIT_BUILD_FUZZ option with
# clang only; the top level then compiles every library with -fsanitize=fuzzer-no-link,address,
# undefined, so libFuzzer's coverage reaches into the parsers. Each target calls the library API
# (never the CLI); DataError and std::invalid_argument are the expected outcomes (fuzz_util.h).
function(graspkit_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_property(GLOBAL APPEND PROPERTY GRASPKIT_FUZZERS ${name})
endfunction()

# The nets layer's JSON readers need no LibTorch: built here from their sources, so that they
# are fuzzed in a build without LibTorch too (and without its link time).
add_library(graspkit_fuzz_nets_json STATIC
  ${PROJECT_SOURCE_DIR}/src/nets/fold_file.cpp
  ${PROJECT_SOURCE_DIR}/src/nets/model_config.cpp
  ${PROJECT_SOURCE_DIR}/src/nets/train_config.cpp)
target_include_directories(graspkit_fuzz_nets_json PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PROJECT_SOURCE_DIR}/src)  # nets/config_fields.h, internal
target_link_libraries(graspkit_fuzz_nets_json PUBLIC graspkit::core graspkit::config nlohmann_json::nlohmann_json)

graspkit_fuzzer(fuzz_rotated_iou rotated_iou_fuzz.cpp graspkit::core)
graspkit_fuzzer(fuzz_json_intrinsics json_intrinsics_fuzz.cpp graspkit::config)
graspkit_fuzzer(fuzz_json_hand_eye json_hand_eye_fuzz.cpp graspkit::config)
graspkit_fuzzer(fuzz_json_grasps json_grasps_fuzz.cpp graspkit::config)
graspkit_fuzzer(fuzz_model_config model_config_fuzz.cpp graspkit_fuzz_nets_json)
graspkit_fuzzer(fuzz_fold_file fold_file_fuzz.cpp graspkit_fuzz_nets_json)
if(TARGET graspkit_data)
  graspkit_fuzzer(fuzz_cornell_labels cornell_labels_fuzz.cpp graspkit::data)
endif()
if(GRASPKIT_HAS_NETS)
  # Links LibTorch: its own target, the slowest to build and to run.
  graspkit_fuzzer(fuzz_checkpoint checkpoint_fuzz.cpp graspkit::nets opencv_core)
endif()

if(GRASPKIT_HAS_SERVE)
  # graspkit serve's request checks and image headers (issue 29), before any pixel is decoded.
  graspkit_fuzzer(fuzz_serve_request serve_request_fuzz.cpp graspkit::serve)
endif()

get_property(_fuzzers GLOBAL PROPERTY GRASPKIT_FUZZERS)
add_custom_target(fuzzers DEPENDS ${_fuzzers})
message(STATUS "graspkit: fuzz targets: ${_fuzzers}")
