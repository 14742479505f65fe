# Debian's mujoco::mujoco target names /usr/include/libqhull_r, which only libqhull-dev provides,
# so every consumer of it fails to configure without that package. Keep the include folders
# that exist. Used by graspkit's own build and by the installed graspkitConfig.cmake, so that
# consumers of graspkit::sim get the same fix.
if(TARGET mujoco::mujoco)
  get_target_property(_graspkit_mj_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_graspkit_mj_existing)
  foreach(_graspkit_dir IN LISTS _graspkit_mj_includes)
    if(EXISTS "${_graspkit_dir}")
      list(APPEND _graspkit_mj_existing "${_graspkit_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_graspkit_mj_existing}")
endif()
