#include "graspkit/sim_bridge/render_look.h"

#include <chrono>
#include <cstdio>

#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/grasp_trial.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/vision/image_io.h"

namespace graspkit::sim {

std::vector<ObjectPlacement> GridPlacements(const std::vector<std::string>& objects, const GridParams& grid) {
  std::vector<ObjectModel> models;
  for (const std::string& name : objects) models.push_back(BuiltinObject(name));
  const std::vector<PlanarPose> poses = GridLayout(models, grid);
  std::vector<ObjectPlacement> out;
  for (size_t i = 0; i < models.size(); ++i) {
    ObjectPlacement pl;
    pl.model = models[i];
    pl.x_m = poses[i].x_m;
    pl.y_m = poses[i].y_m;
    pl.yaw_rad = poses[i].yaw_rad;
    out.push_back(pl);
  }
  return out;
}

RenderLookResult RenderLook(const RenderLookParams& params) {
  GRASPKIT_CHECK_ARG(!params.objects.empty(), "render needs at least one object");
  GRASPKIT_CHECK_ARG(params.fps > 0, "frame rate must be > 0, got ", params.fps);
  SceneParams p = params.scene;
  p.objects = GridPlacements(params.objects, params.grid);
  Scene scene(p);
  scene.Settle(0.3);
  Renderer renderer(scene);
  RenderLookResult r;
  const auto render0 = std::chrono::steady_clock::now();
  const RenderedFrame f = renderer.Render(scene);
  r.render_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - render0).count();
  WriteImageAtomic(params.image, BgrImageOf(f));
  r.written.push_back(params.image.string());
  const GraspCandidate grasp = OracleGrasp(scene, 0);
  r.oracle_grasp = grasp.grasp;
  if (!params.background.empty()) {
    SceneParams empty_params = p;
    empty_params.objects.clear();
    Scene empty(empty_params);
    empty.Settle(0.3);
    Renderer empty_renderer(empty);
    WriteImageAtomic(params.background, BgrImageOf(empty_renderer.Render(empty)));
    r.written.push_back(params.background.string());
  }
  if (!params.frames.empty()) {
    for (const auto& w : WriteFrameFolder(params.frames, f, scene.camera(), scene.X_BC(), grasp.grasp))
      r.written.push_back(w.string());
  }
  if (!params.trial_frames.empty()) {
    const GripperPose pose = GraspToBaseAtDepth(grasp.grasp, *grasp.depth_m, scene.camera(), scene.X_BC());
    int frame = 0;
    double next_t = 0.0;
    const GraspTrialResult t = RunGraspTrial(scene, 0, pose, {}, [&](Scene& s, double time) {
      if (time + 1e-9 < next_t) return;
      next_t += 1.0 / params.fps;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", frame++);
      WriteImageAtomic(params.trial_frames / name, BgrImageOf(renderer.Render(s)));
    });
    r.trial_outcome = ToString(t.outcome);
    r.written.push_back((params.trial_frames / "frame_*.png").string() + " (" + std::to_string(frame) +
                        " frames, grasp " + r.trial_outcome + ")");
  }
  return r;
}

}  // namespace graspkit::sim
