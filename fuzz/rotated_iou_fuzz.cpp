// Rotated IoU and the rectangle metric (graspkit/core/rotated_iou.h, rectangle_metric.h) on two
// grasps decoded from 10 doubles (x, y, w, h, θ each). IoU must lie in [0, 1] and be symmetric
// within 1e-9 whenever all ten values are finite.
#include <cmath>
#include <cstring>
#include <vector>

#include "fuzz_util.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/rotated_iou.h"

namespace {

graspkit::Grasp Decode(const double* v) {
  graspkit::Grasp g;
  g.x = v[0];
  g.y = v[1];
  g.w = v[2];
  g.h = v[3];
  g.theta = v[4];
  return g;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  double v[10] = {};
  std::memcpy(v, data, std::min(size, sizeof v));
  bool finite = true;
  for (const double d : v) finite = finite && std::isfinite(d);
  const graspkit::Grasp a = Decode(v), b = Decode(v + 5);
  try {
    const double ab = graspkit::RotatedIoU(a, b);
    const double ba = graspkit::RotatedIoU(b, a);
    if (finite) {
      if (!(ab >= 0.0 && ab <= 1.0)) graspkit::fuzz::Fail("RotatedIoU(a, b) = " + std::to_string(ab) + " outside [0, 1]");
      if (!(std::abs(ab - ba) <= 1e-9)) {
        graspkit::fuzz::Fail("RotatedIoU not symmetric: " + std::to_string(ab) + " vs " + std::to_string(ba));
      }
    }
    const std::vector<graspkit::Grasp> truth{b};
    const double best = graspkit::BestMatchingIoU(a, truth);
    if (finite && !(best >= 0.0 && best <= 1.0)) graspkit::fuzz::Fail("BestMatchingIoU outside [0, 1]");
    const bool correct = graspkit::IsCorrectGrasp(a, truth);
    if (finite && correct != graspkit::IsCorrectAt(best, 0.25)) {
      graspkit::fuzz::Fail("IsCorrectGrasp disagrees with BestMatchingIoU > 0.25");
    }
    const std::vector<graspkit::Grasp> ranked{a};
    const graspkit::Top1Score s = graspkit::ScoreTop1(&ranked, truth);
    graspkit::RectangleMetricAccumulator acc;
    acc.Add(s);
    acc.Add(&a, truth);
    (void)acc.AccuracyTable();
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
