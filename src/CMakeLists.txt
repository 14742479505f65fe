# Libraries, cut along the heavy dependencies (STYLE.md habit 2). docs/architecture.md draws
# the targets and what each may include. Every source is listed: a new file is a visible change.
function(graspkit_library name)
  add_library(graspkit_${name} ${ARGN})
  add_library(graspkit::${name} ALIAS graspkit_${name})
  set_target_properties(graspkit_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME graspkit_${name})
  target_include_directories(graspkit_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS graspkit_${name} EXPORT graspkitTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# core: Eigen only — geometry, camera, statistics, file I/O, kinematics.
graspkit_library(core
  core/camera.cpp
  core/checksum.cpp
  core/file_io.cpp
  core/grasp.cpp
  core/grasp_pose.cpp
  core/grasp_refinement.cpp
  core/interrupt.cpp
  core/jaw_clearance.cpp
  core/memory_policy.cpp
  core/miss_class.cpp
  core/paired_test.cpp
  core/rectangle_metric.cpp
  core/rotated_box.cpp
  core/rotated_iou.cpp
  core/rotation.cpp
  core/stats.cpp
  core/text.cpp
  core/top_k.cpp
  core/kinematics/analytic_ik.cpp
  core/kinematics/ga_newton_ik.cpp
  core/kinematics/ik_solve.cpp
  core/kinematics/robot_model.cpp)
target_link_libraries(graspkit_core PUBLIC Eigen3::Eigen)

# motion: grasp planning (pre-grasp offset, θ/θ + π flip, table clearance, the IK branch
# nearest the current joints, reachability) and joint trajectories. Eigen only, like core: the
# demo, the pipeline and the simulation all plan through it.
graspkit_library(motion
  motion/grasp_plan.cpp
  motion/trajectory.cpp)
target_link_libraries(graspkit_motion PUBLIC graspkit::core)

# config: the strict-JSON engine and typed structs (intrinsics, hand-eye, grasps). nlohmann-json only.
graspkit_library(config
  config/json_config.cpp
  config/strict_json.cpp)
target_link_libraries(graspkit_config PUBLIC graspkit::core nlohmann_json::nlohmann_json)

if(GRASPKIT_WITH_VISION)
  # data: Cornell loader, splits, statistics, and the object masks of a folder (vision's masks).
  # OpenCV for image I/O.
  graspkit_library(data
    data/cornell.cpp
    data/cornell_masks.cpp
    data/dataset_stats.cpp
    data/splits.cpp)
  target_link_libraries(graspkit_data PUBLIC graspkit::core graspkit::vision opencv_core opencv_imgcodecs
                        nlohmann_json::nlohmann_json PRIVATE opencv_imgproc)

  # vision: drawing, image <-> core views, the synthetic scene.
  graspkit_library(vision
    vision/background_mask.cpp
    vision/colour_masks.cpp
    vision/contact_sheet.cpp
    vision/draw.cpp
    vision/gnuplot.cpp
    vision/image_io.cpp
    vision/image_view.cpp
    vision/object_masks.cpp
    vision/synthetic_scene.cpp
    vision/table_plane.cpp)
  target_link_libraries(graspkit_vision PUBLIC graspkit::core opencv_core opencv_imgproc PRIVATE opencv_imgcodecs)

  # calibration: camera intrinsics and hand-eye from chessboard views (OpenCV calib3d), the
  # board and poses.json readers on the strict-JSON engine, a folder of views (data's image
  # reader) and the reports.
  graspkit_library(calibration
    calibration/board.cpp
    calibration/board_pose.cpp
    calibration/calibration_report.cpp
    calibration/chessboard.cpp
    calibration/hand_eye.cpp
    calibration/hand_eye_views.cpp
    calibration/intrinsics_calibration.cpp
    calibration/robot_poses.cpp)
  target_link_libraries(graspkit_calibration PUBLIC graspkit::core graspkit::config opencv_core opencv_calib3d
                        PRIVATE graspkit::data opencv_imgproc nlohmann_json::nlohmann_json)
endif()

# sim: the MuJoCo 2.2.2 work cell (scene, headless EGL rendering, grasp trials). MuJoCo + EGL,
# no OpenCV.
if(GRASPKIT_HAS_SIM)
  graspkit_library(sim
    sim/calibration_board.cpp
    sim/calibration_views.cpp
    sim/depth_noise.cpp
    sim/grasp_source.cpp
    sim/grasp_trial.cpp
    sim/layout.cpp
    sim/object_set.cpp
    sim/objects.cpp
    sim/renderer.cpp
    sim/scene.cpp
    sim/scene_hifi.cpp
    sim/scene_xml.cpp
    sim/torque_experiment.cpp
    sim/trials.cpp
    sim/xml_lite.cpp)
  target_link_libraries(graspkit_sim PUBLIC graspkit::core graspkit::motion mujoco::mujoco PRIVATE OpenGL::EGL)
endif()

# nets: the LibTorch grasp detector (Faster R-CNN + FPN/AFPN), its training and evaluation.
# Only ops, layers, grasp_rcnn, stage2_heads, detector, diagnose, train, bench_train, data_parallel,
# torch_state_dict and torchvision_resnet include LibTorch (slow to compile). The public headers (include/graspkit/nets) include none; the LibTorch layer's headers are private
# (src/nets/*.h), and so is LibTorch itself: consumers link it only at link time.
if(GRASPKIT_HAS_NETS)
  graspkit_library(nets
    nets/bench_detect.cpp
    nets/bench_train.cpp
    nets/compare_runs.cpp
    nets/cornell_images.cpp
    nets/cross_validate.cpp
    nets/data_parallel.cpp
    nets/detector.cpp
    nets/diagnose.cpp
    nets/distributed.cpp
    nets/evaluate.cpp
    nets/fold_file.cpp
    nets/grasp_rcnn.cpp
    nets/layers.cpp
    nets/letterbox.cpp
    nets/miss_table.cpp
    nets/model_config.cpp
    nets/model_lookup.cpp
    nets/ops.cpp
    nets/stage2_heads.cpp
    nets/test_time_augmentation.cpp
    nets/torch_state_dict.cpp
    nets/torchvision_resnet.cpp
    nets/train.cpp
    nets/train_config.cpp
    nets/train_log.cpp
    nets/train_run.cpp
    nets/zoom.cpp
    nets/inference_detector.cpp)
  target_include_directories(graspkit_nets PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(graspkit_nets PUBLIC graspkit::core graspkit::config graspkit::data opencv_core
                        PRIVATE graspkit::vision torch opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
  # The default model's last fallback: <source tree>/models/default.pt (model_lookup.cpp).
  target_compile_definitions(graspkit_nets PRIVATE GRASPKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Data-parallel training (nets/data_parallel.cpp) uses LibTorch's c10d Gloo backend, whose header
  # needs USE_C10D_GLOO (LibTorch's CMake config does not export it) and Gloo's headers (Debian:
  # libgloo-dev). Without them the build trains one process only: a launcher's WORLD_SIZE > 1
  # is then an error that says so.
  find_path(GRASPKIT_GLOO_INCLUDE_DIR gloo/algorithm.h HINTS ${TORCH_INCLUDE_DIRS})
  if(GRASPKIT_GLOO_INCLUDE_DIR)
    target_compile_definitions(graspkit_nets PRIVATE USE_C10D_GLOO GRASPKIT_HAS_GLOO)
    target_include_directories(graspkit_nets PRIVATE ${GRASPKIT_GLOO_INCLUDE_DIR})
  else()
    message(STATUS "graspkit: no gloo/algorithm.h (libgloo-dev): data-parallel training is not built")
  endif()
  # On a CUDA LibTorch (the GPU machine's PyTorch wheel), ranks on GPUs reduce through NCCL.
  # Debian's LibTorch is CPU only: there the Gloo backend is the only one.
  find_file(GRASPKIT_C10D_NCCL_HEADER torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp HINTS ${TORCH_INCLUDE_DIRS}
            NO_DEFAULT_PATH)
  if(GRASPKIT_GLOO_INCLUDE_DIR AND GRASPKIT_C10D_NCCL_HEADER AND TARGET torch_cuda)
    target_compile_definitions(graspkit_nets PRIVATE USE_C10D_NCCL GRASPKIT_HAS_NCCL)
    message(STATUS "graspkit: data-parallel training on GPUs through NCCL")
  endif()
endif()

# pipeline: image → grasp per object → base-frame pose → joints (graspkit/pipeline). The one
# place the detector, the camera module and the planner meet; `demo` and `detect` run it.
# Without the nets layer only PlanImageGrasp (a given grasp → pose → joints) is built.
if(GRASPKIT_WITH_VISION)
  set(_pipeline_sources pipeline/box_demo.cpp pipeline/object_report.cpp pipeline/object_selection.cpp
                        pipeline/pipeline_input_files.cpp pipeline/plan_image_grasp.cpp)
  if(GRASPKIT_HAS_NETS)
    list(APPEND _pipeline_sources pipeline/detect_run.cpp pipeline/evaluation_run.cpp pipeline/grasp_pipeline.cpp
                                  pipeline/image_demo.cpp)
  endif()
  graspkit_library(pipeline ${_pipeline_sources})
  target_include_directories(graspkit_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(graspkit_pipeline PUBLIC graspkit::motion graspkit::vision graspkit::config graspkit::data
                        opencv_core)
  if(GRASPKIT_HAS_NETS)
    target_link_libraries(graspkit_pipeline PUBLIC graspkit::nets)
    target_compile_definitions(graspkit_pipeline PRIVATE GRASPKIT_PIPELINE_HAS_DETECTOR)
  endif()
endif()

# The simulation's libraries above graspkit::sim (docs/architecture.md), each its own small target so
# that graspkit::sim links no network, OpenCV nor JSON, and graspkit::nets no simulator. All keep the
# namespace graspkit::sim.
if(GRASPKIT_HAS_SIM AND GRASPKIT_WITH_VISION)
  # sim_bridge: the simulator's frames as OpenCV images and as a Cornell-layout folder and, with
  # the nets layer, graspkit::nets' detector behind sim::FrameDetector (sim trials --detector).
  set(_sim_bridge_sources sim_bridge/frame_image.cpp sim_bridge/render_look.cpp)
  if(GRASPKIT_HAS_NETS)
    list(APPEND _sim_bridge_sources sim_bridge/nets_frame_detector.cpp)
  endif()
  graspkit_library(sim_bridge ${_sim_bridge_sources})
  target_link_libraries(graspkit_sim_bridge PUBLIC graspkit::sim opencv_core
                        PRIVATE graspkit::config graspkit::vision)
  if(GRASPKIT_HAS_NETS)
    target_link_libraries(graspkit_sim_bridge PUBLIC graspkit::nets graspkit::pipeline)
  endif()

  # synth: synthetic Cornell-layout sets with simulation-verified labels (graspkit synth).
  graspkit_library(synth synth/synth.cpp synth/synth_labels.cpp synth/synth_report.cpp)
  target_link_libraries(graspkit_synth PUBLIC graspkit::sim graspkit::sim_bridge nlohmann_json::nlohmann_json
                        PRIVATE graspkit::config graspkit::vision opencv_imgproc)

  # calibration_study: the simulated calibration views as the folder `calibrate` reads, and the
  # study of the calibration's error against the truth (sim calibration-views / calibration-study).
  graspkit_library(calibration_study calibration_study/calibration_folder.cpp calibration_study/calibration_report.cpp
                    calibration_study/calibration_study.cpp)
  target_link_libraries(graspkit_calibration_study PUBLIC graspkit::sim nlohmann_json::nlohmann_json
                        PRIVATE graspkit::sim_bridge graspkit::config graspkit::vision graspkit::calibration)

  # benchmarks: clutter removal (RunClutter, ClutterStep), trial and torque results as JSON and,
  # with the nets layer, the pipeline as a clutter planner and the simulated demo (RunSimulatedDemo).
  set(_benchmarks_sources benchmarks/clutter.cpp benchmarks/clutter_report.cpp benchmarks/results_json.cpp)
  if(GRASPKIT_HAS_NETS)
    list(APPEND _benchmarks_sources benchmarks/clutter_pipeline.cpp benchmarks/simulated_demo.cpp)
  endif()
  graspkit_library(benchmarks ${_benchmarks_sources})
  target_link_libraries(graspkit_benchmarks PUBLIC graspkit::sim graspkit::sim_bridge nlohmann_json::nlohmann_json
                        PRIVATE graspkit::config graspkit::vision opencv_imgproc)
  if(GRASPKIT_HAS_NETS)
    target_link_libraries(graspkit_benchmarks PUBLIC graspkit::nets graspkit::pipeline)
  endif()
endif()

# serve: the pipeline as the gRPC service of proto/graspkit/v1 (graspkit serve, detect-remote, the
# lab's bench serve). The C++ stubs are generated at build time by protoc and grpc_cpp_plugin into
# serve_proto (warnings off: generated code); graspkit_serve holds the request checks, the server
# and the client. Not installed: the product executable links it.
if(GRASPKIT_HAS_SERVE)
  set(_proto ${PROJECT_SOURCE_DIR}/proto/graspkit/v1/grasp_service.proto)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(_gen_files ${_gen}/graspkit/v1/grasp_service.pb.cc ${_gen}/graspkit/v1/grasp_service.pb.h
                 ${_gen}/graspkit/v1/grasp_service.grpc.pb.cc ${_gen}/graspkit/v1/grasp_service.grpc.pb.h)
  add_custom_command(OUTPUT ${_gen_files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
    COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto --cpp_out=${_gen} --grpc_out=${_gen}
            --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${_proto}
    DEPENDS ${_proto}
    COMMENT "protoc: C++ stubs of graspkit/v1/grasp_service.proto")
  add_library(graspkit_serve_proto STATIC ${_gen_files})
  target_include_directories(graspkit_serve_proto PUBLIC ${_gen})
  target_link_libraries(graspkit_serve_proto PUBLIC gRPC::grpc++ protobuf::libprotobuf)
  target_compile_options(graspkit_serve_proto PRIVATE -w)

  add_library(graspkit_serve STATIC serve/grasp_client.cpp serve/grasp_server.cpp serve/image_header.cpp
              serve/load_bench.cpp serve/request_convert.cpp)
  add_library(graspkit::serve ALIAS graspkit_serve)
  target_include_directories(graspkit_serve PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(graspkit_serve PUBLIC graspkit::pipeline graspkit_serve_proto
                        PRIVATE graspkit::data graspkit::nets opencv_imgcodecs opencv_imgproc)
  target_compile_definitions(graspkit_serve PRIVATE GRASPKIT_VERSION="${PROJECT_VERSION}")
endif()
