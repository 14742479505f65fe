#pragma once
// Whether this machine renders headless (EGL): the rendering tests skip themselves without it.
#include <string>

#include "graspkit/core/error.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

// True when a renderer can be made; false when EGL is missing; any other failure propagates.
inline bool HaveEgl() {
  try {
    Scene scene(SceneParams{});
    Renderer renderer(scene);
    return true;
  } catch (const DataError& e) {
    if (std::string(e.what()).find("EGL") != std::string::npos) return false;
    throw;
  }
}

}  // namespace graspkit::sim
