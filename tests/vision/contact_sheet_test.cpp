// The contact sheet: its layout, the two boxes' colours where they are drawn, bad input named.
#include "graspkit/vision/contact_sheet.h"

#include <gtest/gtest.h>

namespace graspkit {
namespace {

cv::Vec3b At(const cv::Mat& m, int x, int y) { return m.at<cv::Vec3b>(y, x); }

TEST(ContactSheet, TilesRowByRowWithBothBoxes) {
  const cv::Mat image(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  ContactTile t{image, Grasp{80, 60, 20, 10, 0.0}, Grasp{80, 60, 40, 10, 0.0}, {"pcd0100", "too_big_w"}};
  ContactSheetParams p;
  p.tile_px = 100;
  p.columns = 2;
  const cv::Mat sheet = DrawContactSheet({t, t, t}, p);
  ASSERT_FALSE(sheet.empty());
  EXPECT_EQ(sheet.cols, 200);
  const int cell_h = sheet.rows / 2;
  EXPECT_GT(cell_h, 100);  // crop and caption
  // The crop is centred on the ground truth: its centre row crosses the prediction's jaw edges
  // (red, 40 px wide) outside the ground truth's (green, 20 px wide).
  int red = 0, green = 0;
  for (int x = 0; x < 100; ++x) {
    for (int y = 40; y < 60; ++y) {
      const cv::Vec3b c = At(sheet, x, y);
      if (c[2] > 150 && c[1] < 100 && c[0] < 100) ++red;
      if (c[1] > 150 && c[2] < 100 && c[0] < 100) ++green;
    }
  }
  EXPECT_GT(red, 0);
  EXPECT_GT(green, 0);
  // The fourth cell is empty (white).
  EXPECT_EQ(At(sheet, 150, cell_h + 50), cv::Vec3b(255, 255, 255));
  EXPECT_TRUE(DrawContactSheet({}, p).empty());
}

TEST(ContactSheet, OutsideTheImageIsGrey) {
  const cv::Mat image(50, 50, CV_8UC3, cv::Scalar(255, 255, 255));
  // A ground truth in the corner: part of the crop lies outside.
  const cv::Mat sheet = DrawContactSheet({ContactTile{image, Grasp{2, 2, 10, 6, 0.0}, std::nullopt, {}}});
  EXPECT_EQ(At(sheet, 2, 2), cv::Vec3b(128, 128, 128));
}

TEST(ContactSheet, BadInputIsNamed) {
  try {
    DrawContactSheet({ContactTile{cv::Mat(), Grasp{2, 2, 10, 6, 0.0}, std::nullopt, {}}});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tile 0"), std::string::npos) << e.what();
  }
  ContactSheetParams p;
  p.tile_px = 8;
  EXPECT_THROW(DrawContactSheet({}, p), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
