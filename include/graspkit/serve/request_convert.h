#pragma once
/// @file
/// The service's messages (proto/graspkit/v1/grasp_service.proto) to and from the pipeline's
/// types. Every field is checked before a pixel is decoded (CheckDetectRequest): a wrong size or
/// type, a non-finite number, images of different sizes, a header that claims more pixels than
/// RequestLimits allows — each is a std::invalid_argument whose one line starts with the field's
/// name ("depth.raw_float32.data: 1000 bytes, expected 640x480x4 = 1228800"). No LibTorch here.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/v1/grasp_service.pb.h"

namespace graspkit::serve {

/// How large an image a request may carry (each of colour, depth and background).
struct RequestLimits {
  std::uint32_t max_side_px = 8192;      ///< Width and height. @pre ≥ 1.
  std::uint64_t max_pixels = 25000000;   ///< Width × height (25 Mpx: 75 MB of BGR). @pre ≥ 1.
};

/// What Detect asks for beyond the images: `graspkit detect`'s product options.
struct DetectChoice {
  GraspVariant variant = GraspVariant::kFused;
  ObjectSource objects = ObjectSource::kMask;
  bool accurate = false;
  int top = 5;  ///< Ranked grasps returned. @pre in [0, 1000].
};

/// A decoded Detect request.
struct DetectCall {
  PipelineInput input;
  DetectChoice choice;
  std::vector<std::string> warnings;  ///< A depth image mostly without readings, ...
};

/// Checks every field of `request` without decoding a pixel (the images' sizes come from their
/// headers). @throws std::invalid_argument "<field>: <why>".
void CheckDetectRequest(const v1::DetectRequest& request, const RequestLimits& limits = {});

/// CheckDetectRequest, then the pixels: colour as BGR (CV_8UC3), depth as CV_32FC1 metres,
/// checked as `graspkit detect` checks a depth file (CheckDepthPlausible), then
/// CheckPipelineInput. @throws std::invalid_argument naming the field; graspkit::DataError for
/// pixels that do not decode or a depth without a plausible reading.
DetectCall DecodeDetectRequest(const v1::DetectRequest& request, const RequestLimits& limits = {});

/// A grasp from elsewhere and what PlanImageGrasp needs (a black colour image of the depth's
/// size stands in for the image, which planning does not look at).
struct PlanCall {
  Grasp grasp;
  PipelineInput input;
};
/// @throws as DecodeDetectRequest; the grasp must be finite with w, h > 0.
PlanCall DecodePlanGraspRequest(const v1::PlanGraspRequest& request, const RequestLimits& limits = {});

/// The request `graspkit detect-remote` sends for `input` (as ReadPipelineInput gives it): raw
/// RGB and float32 depth, so that the server sees the very pixels a local run would. Labels are
/// not sent. @pre CheckPipelineInput(input) passes.
v1::DetectRequest MakeDetectRequest(const PipelineInput& input, const DetectChoice& choice);

/// The answer to a Detect: every object, the first `top` ranked grasps, the object source, the
/// foreground fraction and the pipeline's timings (queue, decode and server times are the
/// server's to fill).
void FillDetectResponse(const PipelineResult& result, int top, v1::DetectResponse* response);

/// The inverse of FillDetectResponse, for a client that prints as `graspkit detect` does
/// (labels, masks and the unreturned ranked grasps stay empty).
/// @throws std::invalid_argument for an unknown status or a malformed pose.
PipelineResult ResultFromResponse(const v1::DetectResponse& response);

void ObjectGraspToProto(const ObjectGrasp& object, v1::ObjectGrasp* out);
/// @throws std::invalid_argument for an unknown status or a malformed pose.
ObjectGrasp ObjectGraspFromProto(const v1::ObjectGrasp& object);

/// X as position and unit quaternion.
void PoseToProto(const Eigen::Isometry3d& X, v1::Pose* out);
/// @throws std::invalid_argument "<field>.position_m: not finite" or "<field>.orientation: not a
///   unit quaternion (norm N)"; a norm within 1e-3 of 1 is normalised.
Eigen::Isometry3d PoseFromProto(const v1::Pose& pose, const std::string& field);

/// GraspVariant / ObjectSource and their proto enums; the proto's UNSPECIFIED is the default.
/// @throws std::invalid_argument naming the field for a value outside the enum.
GraspVariant VariantFromProto(int value);
v1::Variant VariantToProto(GraspVariant variant);
ObjectSource ObjectSourceFromProto(int value);
v1::ObjectSource ObjectSourceToProto(ObjectSource source);

}  // namespace graspkit::serve
