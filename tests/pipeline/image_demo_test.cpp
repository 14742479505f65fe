// `graspkit demo --rgb`'s report (graspkit/pipeline/image_demo.h), as JSON and as text.
#include "graspkit/pipeline/image_demo.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace graspkit {
namespace {

TEST(ImageDemo, ReportsTheModelTheObjectsAndThePicture) {
  ImageDemoResult demo;
  demo.model = "models/default.pt";
  demo.description = "ResNet-18";
  demo.drawn = "out/grasps.png";
  demo.result.total_ms = 123.4;
  demo.result.objects.resize(2);
  const nlohmann::json j = ImageDemoJson(demo, "r.png");
  EXPECT_EQ(j["model"], "models/default.pt");
  EXPECT_EQ(j["image"], "r.png");
  EXPECT_EQ(j["objects"].size(), 2u);
  EXPECT_TRUE(j["executed"].is_null());
  EXPECT_EQ(j["files"], nlohmann::json::array({"out/grasps.png"}));
  EXPECT_DOUBLE_EQ(j["ms"].get<double>(), 123.4);
  const std::string text = FormatImageDemo(demo, "r.png");
  EXPECT_EQ(text.rfind("graspkit demo: ResNet-18 on r.png (123 ms)\n", 0), 0u) << text;
  EXPECT_NE(text.find("wrote out/grasps.png\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace graspkit
