#include "graspkit/vision/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "graspkit/core/error.h"

namespace graspkit {

namespace {

constexpr int kCaptionLines = 3;
constexpr int kLinePx = 16;

// The farthest corner of `g` from (cx, cy), pixels.
double Reach(const Grasp& g, double cx, double cy) {
  double r = 0;
  for (const auto& c : g.ToCorners()) r = std::max(r, std::hypot(c.x() - cx, c.y() - cy));
  return r;
}

void DrawBox(cv::Mat& image, const Grasp& g, double x0, double y0, double scale, const cv::Scalar& bgr) {
  std::vector<cv::Point> poly;
  for (const auto& c : g.ToCorners()) {
    // Fixed-point (4 fractional bits) for sub-pixel corners.
    poly.emplace_back(static_cast<int>(std::lround((c.x() - x0) * scale * 16)),
                      static_cast<int>(std::lround((c.y() - y0) * scale * 16)));
  }
  cv::polylines(image, poly, true, bgr, 2, cv::LINE_AA, 4);
  // The opening edge (corner 0 → 1) thicker: which side is w.
  cv::line(image, poly[0], poly[1], bgr, 3, cv::LINE_AA, 4);
}

}  // namespace

cv::Mat DrawContactSheet(const std::vector<ContactTile>& tiles, const ContactSheetParams& params) {
  GRASPKIT_CHECK_ARG(params.tile_px >= 32 && params.tile_px <= 2048,
                     "tile size must be in [32, 2048] px, got ", params.tile_px);
  GRASPKIT_CHECK_ARG(params.columns >= 1, "columns must be >= 1, got ", params.columns);
  GRASPKIT_CHECK_ARG(params.context > 0 && std::isfinite(params.context), "context must be > 0, got ",
                     params.context);
  if (tiles.empty()) return {};
  const int n = static_cast<int>(tiles.size());
  const int columns = std::min(params.columns, n);
  const int rows = (n + columns - 1) / columns;
  const int side = params.tile_px, cell_h = side + kCaptionLines * kLinePx + 4;
  cv::Mat sheet(rows * cell_h, columns * side, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < n; ++i) {
    const ContactTile& t = tiles[i];
    GRASPKIT_CHECK_ARG(!t.bgr.empty() && t.bgr.type() == CV_8UC3, "contact sheet tile ", i,
                       ": expected an 8-bit BGR image, got ",
                       t.bgr.empty() ? "an empty one" : "another type");
    GRASPKIT_CHECK_ARG(t.ground_truth.IsFinite(), "contact sheet tile ", i,
                       ": the ground truth is not finite");
    const Grasp& g = t.ground_truth;
    double half = 0.5 * params.context * std::max(g.w, g.h);
    half = std::max(half, 1.15 * Reach(g, g.x, g.y));
    if (t.prediction && t.prediction->IsFinite())
      half = std::max(half, 1.15 * Reach(*t.prediction, g.x, g.y));
    half = std::max(half, 16.0);
    const double scale = side / (2 * half), x0 = g.x - half, y0 = g.y - half;
    const cv::Mat M = (cv::Mat_<double>(2, 3) << scale, 0, -x0 * scale, 0, scale, -y0 * scale);
    cv::Mat crop;
    cv::warpAffine(t.bgr, crop, M, cv::Size(side, side), cv::INTER_AREA, cv::BORDER_CONSTANT,
                   cv::Scalar(128, 128, 128));
    DrawBox(crop, g, x0, y0, scale, cv::Scalar(0, 200, 0));
    if (t.prediction && t.prediction->IsFinite())
      DrawBox(crop, *t.prediction, x0, y0, scale, cv::Scalar(0, 0, 255));
    const int cx = (i % columns) * side, cy = (i / columns) * cell_h;
    crop.copyTo(sheet(cv::Rect(cx, cy, side, side)));
    for (int l = 0; l < std::min<int>(kCaptionLines, static_cast<int>(t.caption.size())); ++l) {
      cv::putText(sheet, t.caption[l], cv::Point(cx + 4, cy + side + (l + 1) * kLinePx - 3),
                  cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    cv::rectangle(sheet, cv::Rect(cx, cy, side, cell_h), cv::Scalar(200, 200, 200), 1);
  }
  return sheet;
}

}  // namespace graspkit
