#include "graspkit/vision/background_mask.h"

#include <opencv2/imgproc.hpp>

#include "graspkit/core/error.h"
#include "mask_internal.h"

namespace graspkit::vision {

using internal::Ellipse;
using internal::SizeText;

cv::Mat BackgroundDifferenceMask(const cv::Mat& bgr, const cv::Mat& background, const BackgroundParams& p) {
  GRASPKIT_CHECK_ARG(std::isfinite(p.threshold) && p.threshold >= 0,
                     "background threshold must be >= 0, got ", p.threshold);
  GRASPKIT_CHECK_ARG(p.opening_px >= 0, "opening must be >= 0 px, got ", p.opening_px);
  GRASPKIT_CHECK_DATA(!bgr.empty() && bgr.type() == CV_8UC3, "image must be 8-bit BGR (CV_8UC3), got ",
                      bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_DATA(
      !background.empty() && background.type() == CV_8UC3, "background must be 8-bit BGR (CV_8UC3), got ",
      background.empty() ? std::string("an empty image") : cv::typeToString(background.type()));
  GRASPKIT_CHECK_DATA(bgr.size() == background.size(), "background is ", SizeText(background), ", image is ",
                      SizeText(bgr));
  cv::Mat diff;
  cv::absdiff(bgr, background, diff);
  cv::Mat channels[3];
  cv::split(diff, channels);
  cv::Mat largest = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  cv::Mat mask = largest > p.threshold;  // 255 where true
  if (p.opening_px > 1) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, Ellipse(p.opening_px));
  return mask;
}

cv::Mat ApplyForegroundMask(const cv::Mat& bgr, const cv::Mat& mask, const cv::Scalar& fill) {
  GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3, "image must be 8-bit BGR (CV_8UC3), got ",
                     bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_ARG(!mask.empty() && mask.type() == CV_8UC1, "mask must be CV_8UC1, got ",
                     mask.empty() ? std::string("an empty image") : cv::typeToString(mask.type()));
  GRASPKIT_CHECK_ARG(bgr.size() == mask.size(), "mask is ", SizeText(mask), ", image is ", SizeText(bgr));
  cv::Mat out = bgr.clone();
  out.setTo(fill, mask == 0);
  return out;
}

}  // namespace graspkit::vision
