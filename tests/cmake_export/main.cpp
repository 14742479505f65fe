// Uses the installed graspkit: a grasp's IoU with itself and a deprojection.
#include <cmath>
#include <cstdio>

#include <graspkit/core/camera.h>
#include <graspkit/core/rotated_iou.h>

int main() {
  graspkit::Grasp g{320, 240, 40, 20, 0.3};
  graspkit::CameraIntrinsics K{600, 600, 320, 240, 640, 480};
  const auto p = graspkit::Deproject(K, 320, 240, 0.7);
  const bool ok = std::abs(graspkit::RotatedIoU(g, g) - 1.0) < 1e-9 && std::abs(p.z() - 0.7) < 1e-12;
  std::printf("consumer: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
