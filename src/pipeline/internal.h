#pragma once
// Shared by the pipeline's sources.
#include <opencv2/core.hpp>

#include "graspkit/pipeline/grasp_pipeline.h"

namespace graspkit::internal {

// The label at (row, col) of a CV_8UC1, CV_16UC1 or CV_32SC1 image.
int LabelAt(const cv::Mat& labels, int row, int col);

}  // namespace graspkit::internal
