#include "graspkit/sim/renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <string>

#include "graspkit/core/error.h"
#include "scene_internal.h"

namespace graspkit::sim {

int RenderedFrame::ObjectAt(double u, double v) const {
  if (!std::isfinite(u) || !std::isfinite(v)) return -1;
  const long col = std::lround(u), row = std::lround(v);
  if (col < 0 || row < 0 || col >= width || row >= height) return -1;
  const size_t i = static_cast<size_t>(row) * width + col;
  if (i >= segmentation.size()) return -1;
  const int label = segmentation[i];
  return label >= 1 && label != 255 ? label - 1 : -1;
}
namespace {

const char* EglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    default:
      return "EGL error";
  }
}

[[noreturn]] void EglFail(const std::string& call) {
  throw DataError(call + " failed (" + EglErrorName(eglGetError()) +
                  "): headless rendering needs EGL with Mesa's surfaceless platform "
                  "(Debian packages libegl-mesa0, libgl1-mesa-dri)");
}

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// One EGL display for the process (initialising it again is harmless but slow). The platform is
// chosen here, never through the process environment (a library must not setenv): Mesa's
// surfaceless platform when the client extensions offer it, else EGL's default display, which
// follows whatever EGL_PLATFORM the user set.
EGLDisplay Display() {
  static const EGLDisplay display = [] {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);  // NULL before EGL 1.5
    EGLDisplay d = EGL_NO_DISPLAY;
    if (HasExtension(client, "EGL_EXT_platform_base") &&
        HasExtension(client, "EGL_MESA_platform_surfaceless")) {
      auto get_platform_display =
          reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
      if (get_platform_display != nullptr) {
        d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      }
    }
    if (d == EGL_NO_DISPLAY) d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    return d;
  }();
  static const bool initialised = [] {
    EGLint major = 0, minor = 0;
    return display != EGL_NO_DISPLAY && eglInitialize(display, &major, &minor) == EGL_TRUE;
  }();
  if (display == EGL_NO_DISPLAY) {
    EglFail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA) and eglGetDisplay(EGL_DEFAULT_DISPLAY)");
  }
  if (!initialised) EglFail("eglInitialize");
  return display;
}

}  // namespace

struct Renderer::Impl {
  const mjModel* model = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  mjvScene scn;
  mjvOption opt;
  mjrContext con;
  bool scene_made = false, context_made = false;
  int camera_id = -1;

  void MakeCurrent() const {
    if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
      EglFail("eglMakeCurrent (surfaceless)");
    }
  }

  ~Impl() {
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context);
      if (context_made) mjr_freeContext(&con);
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    if (scene_made) mjv_freeScene(&scn);
  }
};

Renderer::Renderer(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  internal::InstallMujocoHandlers();
  Impl& r = *impl_;
  r.model = scene.model();
  r.display = Display();
  // MuJoCo draws into its own framebuffer object, so any OpenGL-capable config will do. The
  // surfaceless platform offers pbuffer configs only (eglChooseConfig defaults to window ones).
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_DEPTH_SIZE,
                                   24,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (eglChooseConfig(r.display, config_attribs, &config, 1, &n) != EGL_TRUE || n < 1) {
    EglFail("eglChooseConfig (pbuffer, RGB8, depth 24, OpenGL)");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) EglFail("eglBindAPI(EGL_OPENGL_API)");
  r.context = eglCreateContext(r.display, config, EGL_NO_CONTEXT, nullptr);
  if (r.context == EGL_NO_CONTEXT) EglFail("eglCreateContext");
  r.MakeCurrent();

  // MuJoCo's calls below may throw DataError (its error handler, scene.h). Their objects are
  // marked for freeing before they are made, so ~Impl releases whatever was allocated: freeing
  // a defaulted or half-made one is safe (mjv_makeScene and mjr_makeContext start by freeing).
  mjv_defaultScene(&r.scn);
  r.scene_made = true;
  mjv_makeScene(r.model, &r.scn, 2000);
  mjv_defaultOption(&r.opt);
  mjr_defaultContext(&r.con);
  r.context_made = true;
  mjr_makeContext(r.model, &r.con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &r.con);
  GRASPKIT_CHECK_DATA(r.con.currentBuffer == mjFB_OFFSCREEN,
                      "MuJoCo could not create its offscreen framebuffer");
  const CameraIntrinsics& K = scene.camera();
  GRASPKIT_CHECK_DATA(r.con.offWidth >= K.width && r.con.offHeight >= K.height, "offscreen buffer ",
                      r.con.offWidth, "x", r.con.offHeight, " is smaller than the camera's ", K.width, "x",
                      K.height);
  r.camera_id = mj_name2id(r.model, mjOBJ_CAMERA, "overhead");
  GRASPKIT_CHECK_DATA(r.camera_id >= 0, "the scene has no camera named 'overhead'");
}

Renderer::~Renderer() = default;

RenderedFrame Renderer::Render(Scene& scene) {
  Impl& r = *impl_;
  GRASPKIT_CHECK_ARG(scene.model() == r.model, "this renderer was made for another scene");
  r.MakeCurrent();
  const CameraIntrinsics& K = scene.camera();
  const int W = K.width, H = K.height;

  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = r.camera_id;
  mjv_updateScene(r.model, scene.data(), &r.opt, nullptr, &cam, mjCAT_ALL, &r.scn);
  // MuJoCo's fixed camera knows only fovy; set the frustum from the intrinsics so that pixel
  // centres project as u = fx·X/Z + cx, v = fy·Y/Z + cy (image y down, OpenGL y up). The pixel
  // grid spans [−0.5, W − 0.5] × [−0.5, H − 0.5]; left/right follow from the centre and the
  // viewport's aspect ratio, which is why fx must equal fy.
  for (int e = 0; e < 2; ++e) {
    mjvGLCamera& gl = r.scn.camera[e];
    const float n = gl.frustum_near;
    gl.frustum_top = static_cast<float>(n * (K.cy + 0.5) / K.fy);
    gl.frustum_bottom = static_cast<float>(-n * (H - 0.5 - K.cy) / K.fy);
    gl.frustum_center = static_cast<float>(n * ((W - 1) / 2.0 - K.cx) / K.fx);
  }
  const double z_near = r.scn.camera[0].frustum_near, z_far = r.scn.camera[0].frustum_far;
  const mjrRect viewport{0, 0, W, H};
  const size_t npx = static_cast<size_t>(W) * H;
  std::vector<unsigned char> rgb_gl(3 * npx), seg_gl(3 * npx);
  std::vector<float> depth_gl(npx);

  r.scn.flags[mjRND_SEGMENT] = 0;
  r.scn.flags[mjRND_IDCOLOR] = 0;
  mjr_render(viewport, &r.scn, &r.con);
  mjr_readPixels(rgb_gl.data(), depth_gl.data(), viewport, &r.con);
  r.scn.flags[mjRND_SEGMENT] = 1;
  r.scn.flags[mjRND_IDCOLOR] = 1;
  mjr_render(viewport, &r.scn, &r.con);
  mjr_readPixels(seg_gl.data(), nullptr, viewport, &r.con);
  r.scn.flags[mjRND_SEGMENT] = 0;
  r.scn.flags[mjRND_IDCOLOR] = 0;

  // Scene geom index → label.
  std::vector<std::uint8_t> label_of_segid(r.scn.ngeom, 0);
  const int platform = mj_name2id(r.model, mjOBJ_BODY, "platform");
  for (int i = 0; i < r.scn.ngeom; ++i) {
    const mjvGeom& g = r.scn.geoms[i];
    if (g.segid < 0 || g.segid >= r.scn.ngeom || g.objtype != mjOBJ_GEOM) continue;
    const int object = scene.ObjectOfGeom(g.objid);
    if (object >= 0) {
      label_of_segid[g.segid] = static_cast<std::uint8_t>(std::min(object + 1, 254));
    } else {
      const int body = r.model->geom_bodyid[g.objid];
      // Whatever is not the world, the platform or an object is the robot.
      if (body != 0 && r.model->body_rootid[body] != platform) label_of_segid[g.segid] = 255;
    }
  }

  RenderedFrame f;
  f.width = W;
  f.height = H;
  f.rgb.resize(3 * npx);
  f.depth_m.resize(npx);
  f.segmentation.resize(npx);
  for (int row = 0; row < H; ++row) {
    const size_t src = static_cast<size_t>(H - 1 - row) * W;  // OpenGL's first row is the bottom one
    const size_t dst = static_cast<size_t>(row) * W;
    std::memcpy(&f.rgb[3 * dst], &rgb_gl[3 * src], 3 * static_cast<size_t>(W));
    for (int col = 0; col < W; ++col) {
      const double d = depth_gl[src + col];
      f.depth_m[dst + col] = static_cast<float>(z_near * z_far / (z_far - d * (z_far - z_near)));
      const unsigned char* c = &seg_gl[3 * (src + col)];
      const int id = c[0] + 256 * c[1] + 65536 * c[2];
      f.segmentation[dst + col] = (id > 0 && id <= r.scn.ngeom) ? label_of_segid[id - 1] : 0;
    }
  }
  return f;
}

}  // namespace graspkit::sim
