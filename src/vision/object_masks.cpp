#include "graspkit/vision/object_masks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "mask_internal.h"

namespace graspkit::vision {

namespace internal {

ObjectMasks CleanAndLabel(const cv::Mat& binary, int opening_px, int min_area_px, const cv::Mat& cut) {
  cv::Mat clean = binary != 0;
  if (opening_px > 1) {
    const cv::Mat k = Ellipse(opening_px);
    cv::morphologyEx(clean, clean, cv::MORPH_OPEN, k);
    cv::morphologyEx(clean, clean, cv::MORPH_CLOSE, k);
  }
  if (!cut.empty()) clean.setTo(0, cut);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(clean, labels, stats, centroids, 8, CV_32S);
  std::vector<int> kept;  // original labels, in raster order of their first pixel
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_area_px) kept.push_back(i);
  }
  std::stable_sort(kept.begin(), kept.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  std::vector<int> relabel(n, 0);
  ObjectMasks out;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    relabel[kept[k]] = static_cast<int>(k) + 1;
    out.areas_px.push_back(stats.at<int>(kept[k], cv::CC_STAT_AREA));
  }
  out.count = static_cast<int>(kept.size());
  for (int r = 0; r < labels.rows; ++r) {
    int* row = labels.ptr<int>(r);
    for (int c = 0; c < labels.cols; ++c) row[c] = relabel[row[c]];
  }
  out.labels = labels;
  return out;
}

}  // namespace internal

using internal::CleanAndLabel;
using internal::SizeText;

ObjectMasks LabelComponents(const cv::Mat& binary, int opening_px, int min_area_px) {
  GRASPKIT_CHECK_ARG(
      !binary.empty() && binary.type() == CV_8UC1, "object mask must be a non-empty CV_8UC1 image, got ",
      binary.empty() ? std::string("an empty one") : "type " + cv::typeToString(binary.type()));
  GRASPKIT_CHECK_ARG(opening_px >= 0, "opening must be >= 0 px, got ", opening_px);
  GRASPKIT_CHECK_ARG(min_area_px >= 0, "minimum object area must be >= 0 px, got ", min_area_px);
  return CleanAndLabel(binary, opening_px, min_area_px, cv::Mat());
}

double MaskIoU(const cv::Mat& a, const cv::Mat& b) {
  for (const cv::Mat* m : {&a, &b}) {
    GRASPKIT_CHECK_ARG(!m->empty() && (m->type() == CV_8UC1 || m->type() == CV_32SC1),
                       "masks must be non-empty CV_8UC1 or CV_32SC1, got ",
                       m->empty() ? std::string("an empty one") : cv::typeToString(m->type()));
  }
  GRASPKIT_CHECK_ARG(a.size() == b.size(), "masks differ in size: ", SizeText(a), " and ", SizeText(b));
  const cv::Mat fa = a != 0, fb = b != 0;
  const int uni = cv::countNonZero(fa | fb);
  if (uni == 0) return 1.0;
  return static_cast<double>(cv::countNonZero(fa & fb)) / uni;
}

std::vector<RotatedBox> ObjectBoxesOfLabels(const cv::Mat& labels) {
  ObjectMasks masks;
  masks.labels = labels;
  double hi = 0;
  if (!labels.empty()) cv::minMaxLoc(labels, nullptr, &hi);
  masks.count = static_cast<int>(hi);
  return ObjectBoxes(masks);
}

std::vector<RotatedBox> ObjectBoxes(const ObjectMasks& masks) {
  if (masks.count == 0) return {};
  GRASPKIT_CHECK_ARG(
      !masks.labels.empty() && masks.labels.type() == CV_32SC1,
      "object labels must be a non-empty CV_32SC1 image, got ",
      masks.labels.empty() ? std::string("an empty one") : cv::typeToString(masks.labels.type()));
  std::vector<std::vector<cv::Point>> pixels(masks.count);
  for (int r = 0; r < masks.labels.rows; ++r) {
    const int* row = masks.labels.ptr<int>(r);
    for (int c = 0; c < masks.labels.cols; ++c) {
      if (row[c] >= 1 && row[c] <= masks.count) pixels[row[c] - 1].emplace_back(c, r);
    }
  }
  std::vector<RotatedBox> boxes;
  for (const std::vector<cv::Point>& px : pixels) {
    if (px.empty()) {
      boxes.push_back(RotatedBox{std::nan(""), std::nan(""), 0, 0, 0});
      continue;
    }
    const cv::RotatedRect rect = cv::minAreaRect(px);
    cv::Point2f q[4];
    rect.points(q);  // consecutive corners
    const Eigen::Vector2d e0(q[1].x - q[0].x, q[1].y - q[0].y), e1(q[2].x - q[1].x, q[2].y - q[1].y);
    const Eigen::Vector2d& along = e0.norm() >= e1.norm() ? e0 : e1;
    RotatedBox b;
    b.x = rect.center.x;
    b.y = rect.center.y;
    b.w = std::max(e0.norm(), e1.norm()) + 1.0;
    b.h = std::min(e0.norm(), e1.norm()) + 1.0;
    b.theta = along.norm() > 0 ? WrapHalfPi(std::atan2(-along.y(), along.x())) : 0.0;
    boxes.push_back(b);
  }
  return boxes;
}

cv::Mat MaskOverlay(const cv::Mat& bgr, const ObjectMasks& masks, double alpha) {
  GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3, "image must be 8-bit BGR (CV_8UC3), got ",
                     bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_ARG(masks.labels.type() == CV_32SC1 && masks.labels.size() == bgr.size(),
                     "object labels must be CV_32SC1 of the image's size ", SizeText(bgr), ", got ",
                     cv::typeToString(masks.labels.type()), " ", SizeText(masks.labels));
  GRASPKIT_CHECK_ARG(alpha >= 0 && alpha <= 1, "overlay alpha must be in [0, 1], got ", alpha);
  // Hues spread by the golden angle: neighbouring labels get distinct colours.
  std::vector<cv::Vec3b> colour(masks.count + 1);
  for (int i = 1; i <= masks.count; ++i) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(std::fmod(i * 137.508, 360.0) / 2.0, 255, 255)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2BGR);
    colour[i] = rgb.at<cv::Vec3b>(0, 0);
  }
  cv::Mat out = bgr.clone();
  for (int r = 0; r < out.rows; ++r) {
    const int* label = masks.labels.ptr<int>(r);
    cv::Vec3b* px = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < out.cols; ++c) {
      if (label[c] < 1 || label[c] > masks.count) continue;
      for (int ch = 0; ch < 3; ++ch) {
        px[c][ch] = cv::saturate_cast<uchar>((1.0 - alpha) * px[c][ch] + alpha * colour[label[c]][ch]);
      }
    }
  }
  const std::vector<RotatedBox> boxes = ObjectBoxes(masks);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i].IsFinite()) continue;
    const Corners k = boxes[i].ToCorners();
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& v : k) poly.emplace_back(cvRound(v.x()), cvRound(v.y()));
    const cv::Vec3b c = colour[i + 1];
    cv::polylines(out, poly, true, cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace graspkit::vision
