// The detector's part of `sim trials`' report (graspkit/sim_bridge/nets_frame_detector.h).
#include "graspkit/sim_bridge/nets_frame_detector.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace graspkit::sim {
namespace {

TEST(NetsFrameDetector, ReportsTheFirstAndTheMeanOfTheRest) {
  NetsFrameDetector d;
  d.describe = "ResNet-18";
  d.params.model = "models/default.pt";
  d.params.pick = GraspPick::kBestScore;
  *d.frame_ms = {900.0, 40.0, 60.0};
  const nlohmann::json j = NetsFrameDetectorJson(d);
  EXPECT_EQ(j["model"], "models/default.pt");
  EXPECT_EQ(j["pick"], "score");
  EXPECT_EQ(j["detections"], 3);
  EXPECT_DOUBLE_EQ(j["first_ms"].get<double>(), 900.0);
  EXPECT_DOUBLE_EQ(j["mean_ms"].get<double>(), 50.0);
  EXPECT_EQ(FormatNetsFrameDetector(d),
            "detector: ResNet-18, 50.0 ms a frame after the first (900 ms) over 3 frames\n");
}

}  // namespace
}  // namespace graspkit::sim
