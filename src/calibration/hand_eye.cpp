#include "graspkit/calibration/hand_eye.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/stats.h"
#include "cv_helpers.h"

namespace graspkit::calibration {
namespace {

using Poses = std::vector<Eigen::Isometry3d>;

constexpr double kMinMotionDeg = 2.0;     // smaller relative rotations carry no axis
constexpr double kMinAxisAngleDeg = 5.0;  // two motion axes closer than this count as parallel

struct MethodName {
  HandEyeMethod method;
  const char* name;
  cv::HandEyeCalibrationMethod cv_method;
};
constexpr MethodName kMethods[] = {
    {HandEyeMethod::kTsai, "tsai", cv::CALIB_HAND_EYE_TSAI},
    {HandEyeMethod::kPark, "park", cv::CALIB_HAND_EYE_PARK},
    {HandEyeMethod::kHoraud, "horaud", cv::CALIB_HAND_EYE_HORAUD},
    {HandEyeMethod::kAndreff, "andreff", cv::CALIB_HAND_EYE_ANDREFF},
    {HandEyeMethod::kDaniilidis, "daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS},
};

void CheckPoses(const Poses& X, const char* what) {
  for (size_t i = 0; i < X.size(); ++i) {
    GRASPKIT_CHECK_ARG(X[i].matrix().allFinite() && IsRotation(X[i].linear(), 1e-6), "hand-eye: ", what, "[",
                       i, "] is not a finite rigid transform");
  }
}

// Refuses a set of robot orientations that does not determine the hand-eye rotation: the
// relative rotations between views (AX = XB's A, as the solver forms them from every pair) must
// include two about non-parallel axes.
void CheckMotions(const Poses& X_BF, HandEyeSetup setup) {
  std::vector<Eigen::Vector3d> axes;
  double largest_deg = 0;
  for (size_t i = 0; i < X_BF.size(); ++i) {
    for (size_t j = i + 1; j < X_BF.size(); ++j) {
      const Eigen::Matrix3d& Ri = X_BF[i].linear();
      const Eigen::Matrix3d& Rj = X_BF[j].linear();
      const Eigen::AngleAxisd a(setup == HandEyeSetup::kEyeInHand ? Eigen::Matrix3d(Ri.transpose() * Rj)
                                                                  : Eigen::Matrix3d(Ri * Rj.transpose()));
      largest_deg = std::max(largest_deg, RadToDeg(a.angle()));
      if (RadToDeg(a.angle()) >= kMinMotionDeg) axes.push_back(a.axis());
    }
  }
  GRASPKIT_CHECK_DATA(!axes.empty(),
                      "hand-eye: the flange orientation hardly changes between the views (largest "
                      "relative rotation ",
                      largest_deg, " deg, need >= ", kMinMotionDeg, " deg)");
  double widest_deg = 0;
  for (size_t a = 0; a < axes.size(); ++a) {
    for (size_t b = a + 1; b < axes.size(); ++b) {
      const double s = std::min(1.0, axes[a].cross(axes[b]).norm());
      widest_deg = std::max(widest_deg, RadToDeg(std::asin(s)));
    }
  }
  GRASPKIT_CHECK_DATA(widest_deg >= kMinAxisAngleDeg,
                      "hand-eye: the flange rotates about one axis only between the "
                      "views (largest angle between two rotation axes ",
                      widest_deg, " deg, need >= ", kMinAxisAngleDeg,
                      " deg); rotate the flange about at least two different axes");
}

// The mean pose: mean translation, and the rotation nearest (Frobenius) to the mean matrix.
Eigen::Isometry3d MeanPose(const Poses& X) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (const Eigen::Isometry3d& x : X) {
    sum += x.linear();
    p += x.translation();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  mean.linear() = svd.matrixU() * D * svd.matrixV().transpose();
  mean.translation() = p / static_cast<double>(X.size());
  return mean;
}

}  // namespace

HandEyeSetup ParseHandEyeSetup(const std::string& name) {
  if (name == "eye-to-hand") return HandEyeSetup::kEyeToHand;
  if (name == "eye-in-hand") return HandEyeSetup::kEyeInHand;
  throw std::invalid_argument("unknown hand-eye setup \"" + name +
                              "\" (expected eye-to-hand or eye-in-hand)");
}

std::string HandEyeSetupName(HandEyeSetup setup) {
  return setup == HandEyeSetup::kEyeToHand ? "eye-to-hand" : "eye-in-hand";
}

HandEyeMethod ParseHandEyeMethod(const std::string& name) {
  for (const MethodName& m : kMethods) {
    if (name == m.name) return m.method;
  }
  throw std::invalid_argument("unknown hand-eye method \"" + name +
                              "\" (expected tsai, park, horaud, andreff or daniilidis)");
}

std::string HandEyeMethodName(HandEyeMethod method) { return kMethods[static_cast<int>(method)].name; }

const std::vector<HandEyeMethod>& AllHandEyeMethods() {
  static const std::vector<HandEyeMethod> all = [] {
    std::vector<HandEyeMethod> methods;
    for (const auto& m : kMethods) methods.push_back(m.method);
    return methods;
  }();
  return all;
}

PoseDifference DifferenceBetween(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b) {
  return {1000.0 * (X_a.translation() - X_b.translation()).norm(),
          RadToDeg(RotationDistance(X_a.linear(), X_b.linear()))};
}

ResidualSummary SummarizeResiduals(const std::vector<PoseDifference>& residuals) {
  std::vector<double> t, r;
  for (const PoseDifference& d : residuals) {
    t.push_back(d.translation_mm);
    r.push_back(d.rotation_deg);
  }
  const SampleSummary st = Summarize(t), sr = Summarize(r);
  return {st.median, st.max, sr.median, sr.max};
}

HandEyeCalibration CalibrateHandEye(const Poses& X_BF, const Poses& X_CM, HandEyeSetup setup,
                                    HandEyeMethod method) {
  GRASPKIT_CHECK_ARG(X_BF.size() == X_CM.size(), "hand-eye: ", X_BF.size(), " robot poses but ", X_CM.size(),
                     " board poses");
  CheckPoses(X_BF, "X_BF");
  CheckPoses(X_CM, "X_CM");
  GRASPKIT_CHECK_DATA(X_BF.size() >= 3, "hand-eye calibration needs at least 3 views, got ", X_BF.size());
  CheckMotions(X_BF, setup);
  const bool to_hand = setup == HandEyeSetup::kEyeToHand;
  // Eye-to-hand passes X_FB as OpenCV's "gripper2base": its "cam2gripper" is then X_BC.
  std::vector<cv::Mat> R_robot, t_robot, R_board, t_board;
  for (size_t i = 0; i < X_BF.size(); ++i) {
    const Eigen::Isometry3d X_robot = to_hand ? X_BF[i].inverse() : X_BF[i];
    R_robot.push_back(detail::RotationMat(X_robot));
    t_robot.push_back(detail::TranslationMat(X_robot));
    R_board.push_back(detail::RotationMat(X_CM[i]));
    t_board.push_back(detail::TranslationMat(X_CM[i]));
  }
  cv::Mat R, t;
  cv::calibrateHandEye(R_robot, t_robot, R_board, t_board, R, t,
                       kMethods[static_cast<int>(method)].cv_method);
  GRASPKIT_CHECK_DATA(!R.empty() && cv::checkRange(R) && cv::checkRange(t), "hand-eye: method ",
                      HandEyeMethodName(method), " gave no finite solution");
  HandEyeCalibration out;
  out.setup = setup;
  out.method = method;
  out.X_camera = detail::IsometryOf(R, t);
  GRASPKIT_CHECK_DATA(IsRotation(out.X_camera.linear(), 1e-6), "hand-eye: method ", HandEyeMethodName(method),
                      " gave a rotation that is not orthonormal");
  // X_FM = X_FB·X_BC·X_CM (eye-to-hand) or X_BM = X_BF·X_FC·X_CM (eye-in-hand) at each view.
  Poses board;
  for (size_t i = 0; i < X_BF.size(); ++i) {
    board.push_back(to_hand ? X_BF[i].inverse() * out.X_camera * X_CM[i] : X_BF[i] * out.X_camera * X_CM[i]);
  }
  out.X_board = MeanPose(board);
  for (size_t i = 0; i < X_BF.size(); ++i) {
    out.residuals.push_back(to_hand ? DifferenceBetween(X_BF[i] * out.X_board, out.X_camera * X_CM[i])
                                    : DifferenceBetween(out.X_board, X_BF[i] * out.X_camera * X_CM[i]));
  }
  out.summary = SummarizeResiduals(out.residuals);
  return out;
}

HandEyeComparison CompareHandEyeMethods(const Poses& X_BF, const Poses& X_CM, HandEyeSetup setup,
                                        HandEyeMethod chosen) {
  HandEyeComparison out;
  out.chosen = CalibrateHandEye(X_BF, X_CM, setup, chosen);
  for (const HandEyeMethod m : AllHandEyeMethods()) {
    HandEyeMethodResult r;
    r.method = m;
    try {
      r.result = m == chosen ? out.chosen : CalibrateHandEye(X_BF, X_CM, setup, m);
      r.ok = true;
      r.from_chosen = DifferenceBetween(r.result.X_camera, out.chosen.X_camera);
      out.spread.translation_mm = std::max(out.spread.translation_mm, r.from_chosen.translation_mm);
      out.spread.rotation_deg = std::max(out.spread.rotation_deg, r.from_chosen.rotation_deg);
    } catch (const std::exception& e) {
      r.error = OneLine(e.what());
    }
    out.methods.push_back(std::move(r));
  }
  return out;
}

}  // namespace graspkit::calibration
