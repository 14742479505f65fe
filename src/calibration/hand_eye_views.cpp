#include "graspkit/calibration/hand_eye_views.h"

#include <map>

#include "graspkit/calibration/board_pose.h"
#include "graspkit/core/error.h"

namespace graspkit::calibration {

BoardViewsHandEye CalibrateHandEyeFromViews(const BoardObservations& seen, const std::vector<RobotPoseView>& poses,
                                            const ChessboardSpec& board, const CameraIntrinsics& K,
                                            HandEyeSetup setup, HandEyeMethod method) {
  std::map<std::string, const RobotPoseView*> pose_of;
  for (const RobotPoseView& p : poses) pose_of[p.image] = &p;
  BoardViewsHandEye out;
  out.rejected = seen.rejected;
  std::vector<Eigen::Isometry3d> X_BF, X_CM;
  for (const BoardObservation& v : seen.found) {
    const auto it = pose_of.find(v.name);
    if (it == pose_of.end()) {
      out.rejected.push_back({v.name, "no robot pose for this image"});
      continue;
    }
    try {
      const BoardPose pose = BoardPoseInCamera(v.corners, board, K);
      X_BF.push_back(it->second->X_BF);
      X_CM.push_back(pose.X_CM);
      out.views.push_back({v.name, pose.rms_px});
    } catch (const DataError& e) {
      out.rejected.push_back({v.name, e.what()});
    }
  }
  RequireViews("hand-eye calibration", out.views.size(), seen.found.size() + seen.rejected.size(), out.rejected);
  out.comparison = CompareHandEyeMethods(X_BF, X_CM, setup, method);
  return out;
}

}  // namespace graspkit::calibration
