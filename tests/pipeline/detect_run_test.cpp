// `graspkit detect`'s report (graspkit/pipeline/detect_run.h), as JSON and as text.
#include "graspkit/pipeline/detect_run.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace graspkit {
namespace {

TEST(DetectRun, ReportsTheSettingAndTheDrawing) {
  DetectRunParams params;
  params.pipeline.model = "models/default.pt";
  params.pipeline.variant = GraspVariant::kRefined;
  params.inference = nets::AccurateInference();
  params.accurate = true;
  DetectRunResult run;
  run.description = "ResNet-18";
  nlohmann::json j = DetectRunJson(run, params, "r.png");
  EXPECT_EQ(j["image"], "r.png");
  EXPECT_EQ(j["model"], "models/default.pt");
  EXPECT_EQ(j["variant"], "refined");
  EXPECT_EQ(j["inference"], nets::ScoredVariantName("refined", params.inference));
  EXPECT_EQ(j["accurate"], true);
  EXPECT_EQ(j["tta"], "flips");
  EXPECT_EQ(j["zoom"]["mode"], "pool");
  EXPECT_TRUE(j["output"].is_null());
  EXPECT_EQ(FormatDetectRun(run, params).rfind("ResNet-18, variant refined\n", 0), 0u);
  params.drawn = "out/grasps.png";
  EXPECT_EQ(DetectRunJson(run, params, "r.png")["output"], "out/grasps.png");
  const std::string text = FormatDetectRun(run, params);
  const std::string drawn = "\ndrawn to out/grasps.png\n";
  ASSERT_GT(text.size(), drawn.size());
  EXPECT_EQ(text.substr(text.size() - drawn.size()), drawn) << text;
}

}  // namespace
}  // namespace graspkit
