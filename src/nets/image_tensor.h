#pragma once
/// @file
/// The one conversion from an OpenCV image to a network input tensor.

#include <array>

#include <opencv2/core.hpp>
#include <torch/types.h>

#include "graspkit/nets/model_config.h"

namespace graspkit::nets {

/// Per-channel normalisation of [0, 1] RGB pixels: (p − mean) / std.
struct PixelNormalization {
  std::array<double, 3> mean{0.485, 0.456, 0.406};  ///< R, G, B.
  std::array<double, 3> std{0.229, 0.224, 0.225};   ///< R, G, B. @pre > 0.
};

/// The normalisation a model was trained with: its pixel_mean and pixel_std.
/// @pre `config` validates (3 values each).
inline PixelNormalization PixelNormalizationOf(const ModelConfig& config) {
  PixelNormalization norm;
  for (int k = 0; k < 3; ++k) {
    norm.mean[k] = config.pixel_mean[k];
    norm.std[k] = config.pixel_std[k];
  }
  return norm;
}

/// An 8-bit BGR image (OpenCV order) → a float32 tensor 3×H×W in RGB order, scaled to [0, 1]
/// and normalised. The tensor owns its memory (the image may be released afterwards).
/// @throws std::invalid_argument when the image is empty, not CV_8UC3, or a std is not > 0.
torch::Tensor BgrImageToTensor(const cv::Mat& bgr, const PixelNormalization& norm = {});

}  // namespace graspkit::nets
