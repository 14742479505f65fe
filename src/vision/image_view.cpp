#include "graspkit/vision/image_view.h"

#include "graspkit/core/error.h"

namespace graspkit {

DepthImageView ViewOfDepth(const cv::Mat& depth) {
  GRASPKIT_CHECK_ARG(!depth.empty(), "depth image is empty");
  GRASPKIT_CHECK_ARG(depth.type() == CV_32FC1, "expected a CV_32FC1 depth image in metres, got OpenCV type ",
                     depth.type());
  return DepthImageView{depth.ptr<float>(0), depth.cols, depth.rows, depth.step1()};
}

}  // namespace graspkit
