# Libraries, cut along the heavy dependencies (STYLE.md habit 2).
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

# core: Eigen only — geometry, camera, kinematics.
file(GLOB GRASPKIT_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp core/kinematics/*.cpp)
graspkit_library(core ${GRASPKIT_CORE_SOURCES})
target_link_libraries(graspkit_core PUBLIC Eigen3::Eigen)

# config: strict JSON <-> typed structs (intrinsics, hand-eye, ...). nlohmann-json only.
file(GLOB GRASPKIT_CONFIG_SOURCES CONFIGURE_DEPENDS config/*.cpp)
graspkit_library(config ${GRASPKIT_CONFIG_SOURCES})
target_link_libraries(graspkit_config PUBLIC graspkit::core nlohmann_json::nlohmann_json)

if(GRASPKIT_WITH_VISION)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  # data: Cornell loader, splits. OpenCV for image I/O.
  file(GLOB GRASPKIT_DATA_SOURCES CONFIGURE_DEPENDS data/*.cpp)
  graspkit_library(data ${GRASPKIT_DATA_SOURCES})
  target_link_libraries(graspkit_data PUBLIC graspkit::core ${OpenCV_LIBS})
  target_include_directories(graspkit_data PUBLIC ${OpenCV_INCLUDE_DIRS})

  # vision: drawing, image <-> core views, background differencing.
  file(GLOB GRASPKIT_VISION_SOURCES CONFIGURE_DEPENDS vision/*.cpp)
  graspkit_library(vision ${GRASPKIT_VISION_SOURCES})
  target_link_libraries(graspkit_vision PUBLIC graspkit::core ${OpenCV_LIBS})
  target_include_directories(graspkit_vision PUBLIC ${OpenCV_INCLUDE_DIRS})
endif()

# sim: the MuJoCo 2.2.2 work cell (scene, headless EGL rendering, grasp trials). MuJoCo + EGL,
# no OpenCV; skipped when either is missing.
option(GRASPKIT_WITH_SIM "Build the MuJoCo simulation layer (graspkit::sim)" ON)
if(GRASPKIT_WITH_SIM)
  find_package(mujoco QUIET)
  find_package(OpenGL QUIET COMPONENTS EGL)
  if(mujoco_FOUND AND OpenGL_EGL_FOUND)
    # Debian's mujoco target names /usr/include/libqhull_r, which only libqhull-dev provides:
    # keep the include folders that exist. Global, so that apps/ and tests/ see it too.
    get_target_property(_mj_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
    set(_mj_existing)
    foreach(_dir IN LISTS _mj_includes)
      if(EXISTS "${_dir}")
        list(APPEND _mj_existing "${_dir}")
      endif()
    endforeach()
    set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_existing}"
                          IMPORTED_GLOBAL TRUE)
    file(GLOB GRASPKIT_SIM_SOURCES CONFIGURE_DEPENDS sim/*.cpp)
    graspkit_library(sim ${GRASPKIT_SIM_SOURCES})
    target_link_libraries(graspkit_sim PUBLIC graspkit::core mujoco::mujoco PRIVATE OpenGL::EGL)
  else()
    message(STATUS "graspkit: MuJoCo or EGL not found, graspkit::sim is not built")
  endif()
endif()

# nets: the LibTorch grasp detector (Faster R-CNN + FPN/AFPN), its training and evaluation.
# Only src/nets/{ops,layers,grasp_rcnn,detector,train}.cpp include LibTorch (slow to compile);
# the public headers grasp_detector.h, train.h, evaluate.h, model_config.h, letterbox.h do not.
option(GRASPKIT_WITH_NETS "Build the LibTorch grasp detector (graspkit::nets) and its commands" ON)
if(GRASPKIT_WITH_VISION AND GRASPKIT_WITH_NETS)
  find_package(Torch REQUIRED)
  file(GLOB GRASPKIT_NETS_SOURCES CONFIGURE_DEPENDS nets/*.cpp)
  graspkit_library(nets ${GRASPKIT_NETS_SOURCES})
  target_link_libraries(graspkit_nets PUBLIC graspkit::core graspkit::config ${TORCH_LIBRARIES} ${OpenCV_LIBS}
                        nlohmann_json::nlohmann_json)
  target_include_directories(graspkit_nets PUBLIC ${OpenCV_INCLUDE_DIRS})
endif()
