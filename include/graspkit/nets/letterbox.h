#pragma once
/// @file
/// Image ↔ network canvas maps, and the training augmentation that moves pixels and grasp labels
/// with one affine map (SPEC §5). No LibTorch here: OpenCV only.
///
/// The detector sees every image on a fixed canvas (ModelConfig::input_width × input_height):
/// the whole image is scaled to fit and centred ("letterboxed"), the rest is filled with the
/// mean colour. Predictions are mapped back to the original pixels with the inverse map.
/// Full frames stay full frames: nothing is cropped around the ground truth.

#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"
#include "graspkit/core/rotated_box.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"

namespace graspkit::nets {

/// The similarity map p_canvas = scale · p_image + offset (pixels, x right, y down).
struct Letterbox {
  double scale = 1.0;  ///< Canvas pixels per image pixel. @pre > 0.
  double offset_x = 0.0;
  double offset_y = 0.0;
};

/// The map that fits `image` inside `canvas` (aspect ratio kept) and centres it.
/// @throws std::invalid_argument for an empty size.
Letterbox FitLetterbox(cv::Size image, cv::Size canvas);

/// The canvas image: `bgr` resized by the letterbox (area interpolation when shrinking) and
/// centred on a `fill`-coloured canvas. @throws std::invalid_argument when `bgr` is empty or not
/// 8-bit 3-channel.
cv::Mat ApplyLetterbox(const cv::Mat& bgr, const Letterbox& box, cv::Size canvas, const cv::Scalar& fill);

/// A grasp moved from image pixels to canvas pixels (θ unchanged, sizes × scale), and back.
Grasp ImageToCanvas(const Grasp& g, const Letterbox& box);
Grasp CanvasToImage(const Grasp& g, const Letterbox& box);

/// A rotated box moved from canvas pixels to image pixels (θ unchanged, sizes ÷ scale).
RotatedBox CanvasToImage(const RotatedBox& b, const Letterbox& box);

/// A per-pixel map on the canvas (any type) brought back to the image: the letterboxed region
/// resized to `image` (bilinear for floating-point maps, nearest otherwise).
cv::Mat CanvasMapToImage(const cv::Mat& canvas_map, const Letterbox& box, cv::Size image);

/// Instance labels (CV_32SC1, 0 background) moved by the 2×3 map `image_to_canvas` onto a
/// `canvas`-sized CV_32SC1 image (nearest neighbour; outside is 0). What training does to an
/// image's object masks with the same map as its pixels (CanvasSample::image_to_canvas).
/// @throws std::invalid_argument for labels that are not CV_32SC1 or hold values above 65535.
cv::Mat WarpLabelsToCanvas(const cv::Mat& labels, const cv::Matx23d& image_to_canvas, cv::Size canvas);

/// A grasp moved by the 2×3 affine map `M` (pixels → pixels) through its corners, so rotation,
/// mirroring and scaling move θ, w and h correctly.
Grasp TransformGrasp(const Grasp& g, const cv::Matx23d& M);

/// An image and its grasps on the canvas.
struct CanvasSample {
  cv::Mat bgr;                ///< canvas-sized, CV_8UC3.
  std::vector<Grasp> grasps;  ///< Canvas pixels; only those whose centre lies on the canvas.
  cv::Matx23d image_to_canvas = cv::Matx23d::eye();
};

/// The colour used for the letterbox border and for pixels rotated in from outside: the model's
/// pixel mean, as 8-bit BGR.
cv::Scalar FillColour(const ModelConfig& config);

/// Letterboxes `bgr` onto the canvas and, when `augment.enabled`, applies a random rotation about
/// the canvas centre, scale, translation and horizontal flip (one affine map for pixels and
/// labels), then brightness, contrast and per-channel colour gains. Deterministic given `rng`.
/// @throws std::invalid_argument for an empty or non-8UC3 image.
CanvasSample AugmentToCanvas(const cv::Mat& bgr, const std::vector<Grasp>& grasps, cv::Size canvas,
                             const AugmentConfig& augment, const cv::Scalar& fill, std::mt19937_64& rng);

}  // namespace graspkit::nets
