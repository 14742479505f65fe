#include "graspkit/vision/colour_masks.h"

#include <array>
#include <string>

#include <opencv2/imgproc.hpp>

#include "graspkit/core/error.h"

namespace graspkit::vision {
namespace {

// A median of 8-bit values from their histogram.
int HistogramMedian(const std::array<long, 256>& hist, long total) {
  long seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += hist[v];
    if (2 * seen >= total) return v;
  }
  return 255;
}

}  // namespace

ObjectMasks ObjectMasksFromColour(const cv::Mat& bgr, const ColourMaskParams& p) {
  GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3,
                     "colour masks need a non-empty CV_8UC3 image, got ",
                     bgr.empty() ? std::string("an empty one") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_ARG(p.chroma_delta > 0 && p.darker_delta > 0 && p.lighter_delta > 0,
                     "colour deltas must be > 0, got chroma ", p.chroma_delta, ", darker ", p.darker_delta,
                     ", lighter ", p.lighter_delta);
  cv::Mat lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);

  // The table colour: the median of the central half, where the table is in a table-top scene.
  const cv::Rect centre(bgr.cols / 4, bgr.rows / 4, std::max(1, bgr.cols / 2), std::max(1, bgr.rows / 2));
  std::array<std::array<long, 256>, 3> hist{};
  for (int r = centre.y; r < centre.y + centre.height; ++r) {
    const cv::Vec3b* row = lab.ptr<cv::Vec3b>(r);
    for (int c = centre.x; c < centre.x + centre.width; ++c) {
      for (int ch = 0; ch < 3; ++ch) ++hist[ch][row[c][ch]];
    }
  }
  const long total = static_cast<long>(centre.area());
  const int table_l = HistogramMedian(hist[0], total), table_a = HistogramMedian(hist[1], total),
            table_b = HistogramMedian(hist[2], total);

  cv::Mat table(bgr.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < lab.rows; ++r) {
    const cv::Vec3b* row = lab.ptr<cv::Vec3b>(r);
    uchar* out = table.ptr<uchar>(r);
    for (int c = 0; c < lab.cols; ++c) {
      const double dl = double(row[c][0]) - table_l;
      const double chroma = std::hypot(double(row[c][1]) - table_a, double(row[c][2]) - table_b);
      const bool differs = chroma > p.chroma_delta || dl < -p.darker_delta || dl > p.lighter_delta;
      out[c] = differs ? 0 : 255;
    }
  }
  // The table region is its largest connected part; the objects are its holes.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(table, labels, stats, centroids, 4, CV_32S);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  cv::Mat object(bgr.size(), CV_8UC1, cv::Scalar(0));
  if (best != 0) {
    const cv::Mat rest = labels != best;
    cv::Mat hole_labels;
    const int holes = cv::connectedComponents(rest, hole_labels, 8, CV_32S);
    std::vector<char> touches_border(holes, 0);
    for (int c = 0; c < bgr.cols; ++c) {
      touches_border[hole_labels.at<int>(0, c)] = 1;
      touches_border[hole_labels.at<int>(bgr.rows - 1, c)] = 1;
    }
    for (int r = 0; r < bgr.rows; ++r) {
      touches_border[hole_labels.at<int>(r, 0)] = 1;
      touches_border[hole_labels.at<int>(r, bgr.cols - 1)] = 1;
    }
    for (int r = 0; r < bgr.rows; ++r) {
      const int* in = hole_labels.ptr<int>(r);
      const uchar* is_rest = rest.ptr<uchar>(r);
      uchar* out = object.ptr<uchar>(r);
      for (int c = 0; c < bgr.cols; ++c) out[c] = is_rest[c] && !touches_border[in[c]] ? 255 : 0;
    }
  }
  return LabelComponents(object, p.opening_px, p.min_area_px);
}

}  // namespace graspkit::vision
