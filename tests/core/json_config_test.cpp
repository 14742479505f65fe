#include "graspkit/config/json_config.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "error_of.h"

namespace graspkit {
namespace {

using test::ErrorOf;

TEST(JsonConfig, IntrinsicsRoundTrip) {
  const CameraIntrinsics K{600, 601, 320, 240, 640, 480, {}};
  const CameraIntrinsics r = IntrinsicsFromJson(IntrinsicsToJson(K));
  EXPECT_EQ(r.fx, 600);
  EXPECT_EQ(r.fy, 601);
  EXPECT_EQ(r.width, 640);
}

TEST(JsonConfig, IntrinsicsStrictKeys) {
  nlohmann::json j = IntrinsicsToJson({600, 600, 320, 240, 640, 480, {}});
  j["fxx"] = 1;
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("unknown key \"fxx\""), std::string::npos);
  j.erase("fxx");
  j.erase("cy");
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("missing key \"cy\""), std::string::npos);
  j["cy"] = "240";
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("\"cy\" must be a number"), std::string::npos);
  j["cy"] = 240;
  j["width"] = 640.5;
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("\"width\" must be an integer"), std::string::npos);
  j["width"] = 4294967936LL;  // 2^32 + 640 must not wrap to 640
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("out of range"), std::string::npos);
  j["width"] = 640;
  j["fx"] = 0;
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("fx"), std::string::npos);
}

TEST(JsonConfig, IntrinsicsDistortion) {
  CameraIntrinsics K{600, 601, 320, 240, 640, 480, {}};
  EXPECT_FALSE(IntrinsicsToJson(K).contains("distortion"));  // written only when there is some
  for (const std::vector<double>& d : {std::vector<double>{-0.28, 0.09, 0.0012, -0.0008},
                                       std::vector<double>{-0.28, 0.09, 0.0012, -0.0008, -0.012},
                                       std::vector<double>{0.59, -2.9, 0.0007, -0.0002, 1.6, 0.47, -2.7, 1.5}}) {
    K.distortion = d;
    EXPECT_EQ(IntrinsicsFromJson(IntrinsicsToJson(K)).distortion, d);
  }
  nlohmann::json j = IntrinsicsToJson(K);
  j["distortion"] = {0.1, 0.2, 0.3};
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); })
                .find("camera intrinsics: key \"distortion\" must hold 4, 5 or 8 numbers"),
            std::string::npos)
      << ErrorOf<DataError>([&] { IntrinsicsFromJson(j); });
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("got 3"), std::string::npos);
  j["distortion"] = nlohmann::json::array();
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("got 0"), std::string::npos);
  j["distortion"] = {0.1, 0.2, "0.3", 0.4};
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("\"distortion\" must be an array of numbers"),
            std::string::npos);
  j["distortion"] = 0.1;
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("\"distortion\" must be an array of numbers, got 0.1"),
            std::string::npos);
  j["distortion"] = nullptr;
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("\"distortion\" must be an array of numbers"),
            std::string::npos);  // Coefficients that fold the image over (no inverse near its corners) are refused on reading.
  j["distortion"] = {-5.0, 0.0, 0.0, 0.0};
  EXPECT_NE(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).find("the distortion cannot be undone at pixel"),
            std::string::npos)
      << ErrorOf<DataError>([&] { IntrinsicsFromJson(j); });
}

TEST(JsonConfig, GraspStrictKeys) {
  const Grasp g = GraspFromJson({{"x", 1}, {"y", 2}, {"w", 3}, {"h", 4}, {"theta_deg", 100}, {"score", 0.5}});
  EXPECT_NEAR(g.theta, DegToRad(-80), 1e-12);  // wrapped into [−90°, 90°)
  EXPECT_EQ(g.score, 0.5);
  EXPECT_NE(ErrorOf<DataError>([] { GraspFromJson({{"x", 1}, {"y", 2}, {"w", 3}, {"h", 4}}); }).find("theta_deg"),
            std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { GraspFromJson({{"x", 1}, {"y", 2}, {"w", -3}, {"h", 4}, {"theta_deg", 0}}); }).find("w and h"),
            std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { GraspListFromJson(nlohmann::json::object(), "p.json"); }).find("p.json"), std::string::npos);
}

// What `draw` and `score` read (issue 25 item 8): an unknown key anywhere in a label list or a
// prediction file is an error naming the key and where it is.
TEST(JsonConfig, LabelAndPredictionFilesRejectUnknownKeys) {
  const nlohmann::json grasp = {{"x", 1}, {"y", 2}, {"w", 3}, {"h", 4}, {"theta_deg", 0}};
  nlohmann::json extra = grasp;
  extra["label"] = 3;
  EXPECT_EQ(ErrorOf<DataError>([&] { GraspListFromJson(nlohmann::json::array({grasp, extra}), "g.json"); }),
            "g.json[1]: unknown key \"label\"");
  EXPECT_EQ(ErrorOf<DataError>([&] { PredictionsFromJson({{"pcd0001", nlohmann::json::array({extra})}}, "p.json"); }),
            "p.json: pcd0001[0]: unknown key \"label\"");
  EXPECT_EQ(ErrorOf<DataError>([&] { PredictionsFromJson({{"pcd0001", nlohmann::json::array({grasp})}, {"model", "m.pt"}}, "p.json"); }),
            "p.json: model: expected an array of grasps, got string");
  EXPECT_EQ(PredictionsFromJson({{"pcd0001", nlohmann::json::array({grasp})}}, "p.json").at("pcd0001").size(), 1u);
}

TEST(JsonConfig, HandEyeForms) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 1, 2, 3;
  const Eigen::Isometry3d r = HandEyeFromJson(HandEyeToJson(X));
  EXPECT_TRUE(r.isApprox(X));
  const Eigen::Isometry3d bare = HandEyeFromJson(HandEyeToJson(X).at("X_BC"));
  EXPECT_TRUE(bare.isApprox(X));
}

TEST(JsonConfig, HandEyeErrors) {
  nlohmann::json j = HandEyeToJson(Eigen::Isometry3d::Identity());
  j["X_BC"][0][0] = 2.0;
  EXPECT_NE(ErrorOf<DataError>([&] { HandEyeFromJson(j); }).find("orthonormal"), std::string::npos);
  j["X_BC"][0][0] = 1.0;
  j["X_BC"][3][3] = 2.0;
  EXPECT_NE(ErrorOf<DataError>([&] { HandEyeFromJson(j); }).find("last row"), std::string::npos);
  j["X_BC"][3] = {0, 0, 1};
  EXPECT_NE(ErrorOf<DataError>([&] { HandEyeFromJson(j); }).find("row 3"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([&] { HandEyeFromJson(nlohmann::json::array({1, 2})); }).find("4 rows"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([&] { HandEyeFromJson({{"X_CB", 1}}); }).find("unknown key"), std::string::npos);
}

TEST(JsonConfig, MessagesQuoteValuesShortened) {
  nlohmann::json j = IntrinsicsToJson({600, 600, 320, 240, 640, 480, {}});
  j["fx"] = "abc";
  EXPECT_EQ(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }), "camera intrinsics: key \"fx\" must be a number, got \"abc\"");
  j["fx"] = std::string(10000, 'x');
  EXPECT_LT(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }).size(), 150u);
  // A misspelt key: the typo is unknown and the right key missing, in one line.
  j.erase("fx");
  j["fxx"] = 600;
  EXPECT_EQ(ErrorOf<DataError>([&] { IntrinsicsFromJson(j); }), "camera intrinsics: unknown key \"fxx\"; missing key \"fx\"");
  nlohmann::json rows = HandEyeToJson(Eigen::Isometry3d::Identity()).at("X_BC");
  rows[1][2] = "0";
  EXPECT_EQ(ErrorOf<DataError>([&] { HandEyeFromJson(rows); }), "hand-eye X_BC: element [1][2] must be a number, got \"0\"");
  rows[1] = nlohmann::json::array();
  for (int k = 0; k < 10000; ++k) rows[1].push_back(k);
  EXPECT_LT(ErrorOf<DataError>([&] { HandEyeFromJson(rows); }).size(), 150u);
  EXPECT_EQ(ErrorOf<DataError>([] { GraspFromJson(nlohmann::json::array({1, 2}), "p.json: pcd0100[0]"); }),
            "p.json: pcd0100[0]: expected a JSON object, got [1,2]");
}

TEST(JsonConfig, ParseErrorNamesTheSource) {
  EXPECT_NE(ErrorOf<DataError>([] { ParseJson("{\"a\": ", "cam.json"); }).find("cam.json"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { ParseJson("{\"a\": 1e400}", "cam.json"); }).find("cam.json"), std::string::npos);
}

TEST(JsonConfig, DuplicateAndDeepInputsAreRejectedWhenParsed) {
  // Issue 14 rows 1 and 5: "fx" twice in camera.json was accepted (the last won).
  EXPECT_EQ(ErrorOf<DataError>([] {
              IntrinsicsFromJson(ParseJson(
                  "{\"fx\": 600, \"fy\": 600, \"cx\": 320, \"cy\": 240, \"width\": 640, \"height\": 480, "
                  "\"fx\": 60}",
                  "cam.json"));
            }),
            "cam.json: duplicate key \"fx\"");
  EXPECT_EQ(ErrorOf<DataError>([] {
              HandEyeFromJson(ParseJson("{\"X_BC\": " + std::string(100000, '[') + "}", "X_BC.json"));
            }),
            "X_BC.json: JSON nested deeper than 200 levels");
  // A grasp list of 10k numbers in place of a grasp: shortened.
  std::string list = "[[";
  for (int k = 0; k < 10000; ++k) list += (k ? "," : "") + std::to_string(k);
  list += "]]";
  EXPECT_LT(ErrorOf<DataError>([&] { GraspListFromJson(ParseJson(list, "g.json"), "g.json"); }).size(), 150u);
}

}  // namespace
}  // namespace graspkit
