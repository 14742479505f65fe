// Image → grasp → gripper pose in the robot base → UR5 joints, from C++.
#include <cstdio>

#include <graspkit/pipeline/grasp_pipeline.h>
#include <graspkit/vision/synthetic_scene.h>

int main(int argc, char** argv) {
  const graspkit::SyntheticScene scene = graspkit::MakeSyntheticScene();  // or your RGB-D frame
  graspkit::PipelineParams params;
  if (argc > 1) params.model = argv[1];  // default: $GRASPKIT_MODEL or the shipped model
  params.plan.table_z_m = 0.0;           // the table top's height in the base frame
  graspkit::GraspPipeline pipeline(params);

  graspkit::PipelineInput in;
  in.bgr = scene.rgb;        // CV_8UC3 colour
  in.depth = scene.depth;    // CV_32FC1 depth, metres
  in.camera = scene.camera;  // intrinsics (graspkit::IntrinsicsFromJson reads camera.json)
  in.X_BC = scene.X_BC;      // hand-eye: the camera in the robot base
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
  X_FT.translation().z() = 0.15;  // flange → gripper centre
  in.robot = graspkit::RobotModel::Ur5().WithTool(X_FT);

  for (const graspkit::ObjectGrasp& o : pipeline.Run(in).objects) {
    if (!o) return std::printf("no grasp: %s (%s)\n", ToString(o.status), o.reason.c_str()), 1;
    const Eigen::Vector3d p = o.pose->X_BG.translation();
    std::printf("grasp at (%.0f, %.0f) px, theta %.2f rad -> p_BG (%.3f, %.3f, %.3f) m, opening %.3f m\n",
                o.grasp->x, o.grasp->y, o.grasp->theta, p.x(), p.y(), p.z(), o.pose->opening_m);
    std::printf("UR5 joints at the grasp (rad):");
    for (int i = 0; i < 6; ++i) std::printf(" %.3f", o.plan->q_grasp[i]);
    std::printf("\n");
  }
  return 0;
}
