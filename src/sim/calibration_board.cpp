// The chessboard the gripper holds for hand-eye calibration: its geometry and its MJCF.
#include <cmath>
#include <sstream>

#include "graspkit/core/error.h"
#include "graspkit/sim/scene.h"
#include "mjcf_writer.h"
#include "scene_internal.h"

namespace graspkit::sim {

using Eigen::Vector3d;
using internal::Num;
using internal::Vec;

namespace {
// The black squares stand this far proud of the white plate: far above the depth buffer's
// resolution at these distances (≈ 1 µm), far below what shifts a corner (≈ 0.05 mm).
constexpr double kSquareRelief = 5e-5;
constexpr double kPlateThickness = 0.004;
}  // namespace

void HeldChessboard::Validate() const {
  GRASPKIT_CHECK_ARG(cols >= 2 && cols <= 30, "chessboard cols (inner corners) must be in [2, 30], got ", cols);
  GRASPKIT_CHECK_ARG(rows >= 2 && rows <= 30, "chessboard rows (inner corners) must be in [2, 30], got ", rows);
  GRASPKIT_CHECK_ARG(std::isfinite(square_m) && square_m >= 0.005 && square_m <= 0.1,
                     "chessboard square must be in [0.005, 0.1] m, got ", square_m);
  GRASPKIT_CHECK_ARG(std::isfinite(margin_m) && margin_m >= 0.005 && margin_m <= 0.1,
                     "chessboard margin must be in [0.005, 0.1] m, got ", margin_m);
  GRASPKIT_CHECK_ARG(std::isfinite(standoff_m) && standoff_m >= 0.12 && standoff_m <= 0.5,
                     "chessboard standoff must be in [0.12, 0.5] m (past the fingertips), got ", standoff_m);
}

Vector3d HeldChessboard::p_MCentre() const { return {(cols - 1) * square_m / 2, (rows - 1) * square_m / 2, 0.0}; }

Eigen::Vector2d HeldChessboard::half_size_m() const {
  return {(cols + 1) * square_m / 2 + margin_m, (rows + 1) * square_m / 2 + margin_m};
}

Eigen::Isometry3d HeldChessboard::X_FM() const {
  // Face towards +z_F, so z_M = −z_F: a half turn about x_F.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Vector3d(1, -1, -1).asDiagonal();
  X.translation() = Vector3d(0, 0, standoff_m) - X.linear() * p_MCentre();
  return X;
}

namespace internal {

void WriteHeldBoard(std::ostringstream& os, const HeldChessboard& b, const std::string& indent) {
  const Eigen::Isometry3d X_FM = b.X_FM();
  const Eigen::Vector2d half = b.half_size_m();
  const auto in_F = [&](const Vector3d& p_M) { return Vec(X_FM * p_M); };
  const std::string none = "contype=\"0\" conaffinity=\"0\" mass=\"0.001\"";
  // The post from the palm to the back of the plate, between the fingers.
  os << indent << "<geom name=\"board_post\" type=\"cylinder\" " << none << " size=\"0.008\" fromto=\"0 0 0.05 0 0 "
     << Num(b.standoff_m - kPlateThickness) << "\" rgba=\"0.3 0.3 0.3 1\"/>\n";
  const Vector3d centre = b.p_MCentre();
  os << indent << "<geom name=\"board_plate\" type=\"box\" " << none << " size=\""
     << Vec({half.x(), half.y(), kPlateThickness / 2}) << "\" pos=\""
     << in_F(centre + Vector3d(0, 0, kPlateThickness / 2)) << "\" quat=\"0 1 0 0\" material=\"board_white\"/>\n";
  const double s = b.square_m;
  for (int a = 0; a <= b.cols; ++a) {
    for (int c = 0; c <= b.rows; ++c) {
      if ((a + c) % 2 != 0) continue;
      // Square (a, c) spans x ∈ [(a − 1)s, a·s], y ∈ [(c − 1)s, c·s] in M.
      const Vector3d p_M((a - 0.5) * s, (c - 0.5) * s, -kSquareRelief / 2);
      os << indent << "<geom name=\"board_sq_" << a << "_" << c << "\" type=\"box\" " << none << " size=\""
         << Vec({s / 2, s / 2, kSquareRelief / 2}) << "\" pos=\"" << in_F(p_M)
         << "\" quat=\"0 1 0 0\" material=\"board_black\"/>\n";
    }
  }
}

void WriteBoardMaterials(std::ostringstream& os) {
  os << "    <material name=\"board_white\" rgba=\"0.92 0.92 0.92 1\" specular=\"0\" shininess=\"0\"/>\n"
     << "    <material name=\"board_black\" rgba=\"0.04 0.04 0.04 1\" specular=\"0\" shininess=\"0\"/>\n";
}

}  // namespace internal
}  // namespace graspkit::sim
