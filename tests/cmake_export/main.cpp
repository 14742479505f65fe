// Uses the installed graspkit: one call into every exported target, so that each links.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <graspkit/calibration/hand_eye.h>
#include <graspkit/config/json_config.h>
#include <graspkit/core/camera.h>
#include <graspkit/core/rotated_iou.h>
#include <graspkit/core/stats.h>
#include <graspkit/data/splits.h>
#include <graspkit/motion/grasp_plan.h>
#include <graspkit/nets/model_config.h>
#include <graspkit/pipeline/grasp_pipeline.h>
#include <graspkit/sim/grasp_source.h>
#include <graspkit/benchmarks/clutter.h>
#include <graspkit/calibration_study/calibration_study.h>
#include <graspkit/sim/layout.h>
#include <graspkit/sim_bridge/frame_image.h>
#include <graspkit/synth/synth.h>
#include <graspkit/vision/synthetic_scene.h>
#include <nlohmann/json.hpp>

int main() {
  bool ok = true;
  auto check = [&](bool c, const char* what) {
    if (!c) std::printf("consumer: %s FAILED\n", what);
    ok = ok && c;
  };
  const graspkit::Grasp g{320, 240, 40, 20, 0.3};
  const graspkit::CameraIntrinsics K{600, 600, 320, 240, 640, 480, {}};
  check(std::abs(graspkit::RotatedIoU(g, g) - 1.0) < 1e-9, "core: RotatedIoU");
  check(std::abs(graspkit::Deproject(K, 320, 240, 0.7).z() - 0.7) < 1e-12, "core: Deproject");
  check(graspkit::Median({3, 1, 2}) == 2.0, "core: Median");
  check(graspkit::IntrinsicsToJson(K).at("fx") == 600.0, "config: IntrinsicsToJson");
  check(graspkit::calibration::ParseHandEyeMethod("park") == graspkit::calibration::HandEyeMethod::kPark,
        "calibration: ParseHandEyeMethod");
  check(graspkit::MakeFolds({1, 2, 3, 4}, 2, graspkit::SplitKind::kImageWise).size() == 2, "data: MakeFolds");
  const graspkit::SyntheticScene scene = graspkit::MakeSyntheticScene();
  check(scene.rgb.cols == 640, "vision: MakeSyntheticScene");
  graspkit::PipelineInput in;
  in.bgr = scene.rgb;
  in.depth = scene.depth;
  in.camera = scene.camera;
  in.X_BC = scene.X_BC;
  in.robot = graspkit::RobotModel::Ur5();
  const graspkit::ObjectGrasp o = graspkit::PlanImageGrasp(scene.grasp, in, {});
  check(o.pose.has_value() && o.plan.has_value(), "pipeline + motion: PlanImageGrasp");
  check(o.plan && o.plan->q_pre.allFinite(), "motion: GraspPlan");
  check(graspkit::nets::ModelPreset("cpu").backbone_depth > 0, "nets: ModelPreset");
  check(graspkit::sim::ParseGraspPick("score") == graspkit::sim::GraspPick::kBestScore, "sim: ParseGraspPick");
  graspkit::sim::RenderedFrame f;
  f.width = f.height = 1;
  f.rgb = {10, 20, 30};
  f.depth_m = {0.5f};
  f.segmentation = {1};
  check(graspkit::sim::BgrImageOf(f).at<cv::Vec3b>(0, 0)[0] == 30, "sim_bridge: BgrImageOf");
  check(graspkit::sim::FootprintOf(graspkit::sim::BuiltinObject("banana")).area() > 0, "sim: FootprintOf");
  check(graspkit::sim::SynthSampleName(7) == "pcd0007", "synth: SynthSampleName");
  check(graspkit::sim::ParseClutterSceneType("pile") == graspkit::sim::ClutterSceneType::kPile,
        "benchmarks: ParseClutterSceneType");
  graspkit::sim::CalibrationStudyParams study;
  study.seeds = 0;
  bool threw = false;
  try {
    study.Validate();
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  check(threw, "calibration_study: CalibrationStudyParams::Validate");
  std::printf("consumer: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
