// TrialsResult's derived figures, on a hand-filled result (no physics).
#include <gtest/gtest.h>

#include "graspkit/sim/trials.h"

namespace graspkit::sim {
namespace {

TEST(TrialsResult, MeanSceneBuildTimeIsZeroWithNoSceneBuilt) {
  TrialsResult r;
  EXPECT_EQ(r.scene_build_wall_s_mean(), 0.0);
  r.scenes_built = 4;
  r.scene_build_wall_s = 0.5;
  EXPECT_DOUBLE_EQ(r.scene_build_wall_s_mean(), 0.125);
}

}  // namespace
}  // namespace graspkit::sim
