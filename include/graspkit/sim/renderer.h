#pragma once
/// @file
/// Headless rendering of the overhead RGB-D camera (SPEC §7): colour, depth in metres and a
/// per-object segmentation, through an EGL context without a window (Mesa's surfaceless
/// platform, picked with `eglGetPlatformDisplayEXT`) and MuJoCo's offscreen framebuffer.

#include <cstdint>
#include <memory>
#include <vector>

#include "graspkit/core/camera.h"
#include "graspkit/sim/scene.h"

namespace graspkit::sim {

/// One frame of the overhead camera, row-major, top row first, `width × height` pixels.
struct RenderedFrame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 bytes a pixel, R G B.
  /// Depth Z along the optical axis, metres (MuJoCo's z-buffer linearised with its near and
  /// far planes); the far plane where nothing was drawn.
  std::vector<float> depth_m;
  /// Per-object labels: 0 background (floor, platform), k + 1 object k of the scene, 255 the
  /// robot (arm and gripper).
  std::vector<std::uint8_t> segmentation;

  /// A view of the depth for the camera module (graspkit/core/camera.h).
  DepthImageView depth_view() const { return {depth_m.data(), width, height, 0}; }
  /// The scene object k whose label lies at the rounded pixel (u, v), or −1: background, the
  /// robot, outside the frame or a non-finite coordinate.
  int ObjectAt(double u, double v) const;
};

/// Renders a scene's overhead camera with the scene's intrinsics (SceneParams::camera).
/// Owns an EGL context and MuJoCo's GPU resources for one compiled model; not copyable.
/// Rendering does not change the simulation.
class Renderer {
 public:
  /// Creates the EGL context and uploads the scene's model. The display is Mesa's surfaceless
  /// platform when EGL offers EGL_MESA_platform_surfaceless, else `eglGetDisplay(
  /// EGL_DEFAULT_DISPLAY)` (which honours the caller's EGL_PLATFORM). The process environment
  /// is never changed.
  /// @throws DataError when no EGL display or OpenGL context can be created (the message
  ///   names the failing EGL call and the packages that provide it), or when MuJoCo fails to
  ///   make its rendering context (MuJoCo's message).
  explicit Renderer(const Scene& scene);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Colour, depth and segmentation of the scene's current state.
  /// @pre `scene` is the scene this renderer was made for.
  /// @throws std::invalid_argument when given another scene.
  RenderedFrame Render(Scene& scene);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspkit::sim
