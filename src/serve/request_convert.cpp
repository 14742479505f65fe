#include "graspkit/serve/request_convert.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/data/cornell.h"
#include "graspkit/serve/image_header.h"

namespace graspkit::serve {
namespace {

[[noreturn]] void Fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

std::string Num(double v) { return internal::Concat(v); }

void CheckFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) Fail(field, "not finite (" + Num(v) + ")");
}

struct Size {
  std::uint32_t width = 0, height = 0;
  bool operator==(const Size& o) const { return width == o.width && height == o.height; }
  std::string Text() const { return std::to_string(width) + "x" + std::to_string(height); }
};

void CheckSize(const Size& s, const RequestLimits& limits, const std::string& field) {
  if (s.width == 0 || s.height == 0) Fail(field, "the image is " + s.Text() + " pixels");
  if (s.width > limits.max_side_px || s.height > limits.max_side_px ||
      std::uint64_t{s.width} * s.height > limits.max_pixels) {
    Fail(field, "the image claims " + s.Text() + " pixels, more than the server takes (sides up to " +
                    std::to_string(limits.max_side_px) + ", " + std::to_string(limits.max_pixels) + " pixels)");
  }
}

void CheckRawBytes(const std::string& data, const Size& s, int bytes_per_pixel, const std::string& field) {
  const std::uint64_t expected = std::uint64_t{s.width} * s.height * bytes_per_pixel;
  if (data.size() != expected) {
    Fail(field + ".data", std::to_string(data.size()) + " bytes, expected " + s.Text() + "x" +
                              std::to_string(bytes_per_pixel) + " = " + std::to_string(expected));
  }
}

// The colour image's size from its header or raw fields, checked.
Size CheckColour(const v1::ColorImage& image, const RequestLimits& limits, const std::string& field) {
  Size s;
  switch (image.format_case()) {
    case v1::ColorImage::kEncoded: {
      const ImageHeader h = ReadImageHeader(image.encoded(), field + ".encoded");
      s = {h.width, h.height};
      CheckSize(s, limits, field + ".encoded");
      return s;
    }
    case v1::ColorImage::kRawRgb8:
      s = {image.raw_rgb8().width(), image.raw_rgb8().height()};
      CheckSize(s, limits, field + ".raw_rgb8");
      CheckRawBytes(image.raw_rgb8().data(), s, 3, field + ".raw_rgb8");
      return s;
    default:
      Fail(field, "no image (set encoded or raw_rgb8)");
  }
}

Size CheckDepth(const v1::DepthImage& depth, const RequestLimits& limits) {
  Size s;
  switch (depth.format_case()) {
    case v1::DepthImage::kRawFloat32:
      s = {depth.raw_float32().width(), depth.raw_float32().height()};
      CheckSize(s, limits, "depth.raw_float32");
      CheckRawBytes(depth.raw_float32().data(), s, 4, "depth.raw_float32");
      return s;
    case v1::DepthImage::kPng16: {
      const ImageHeader h = ReadImageHeader(depth.png16().png(), "depth.png16.png");
      if (h.format != ImageHeader::Format::kPng || h.png_colour_type != 0 || h.bit_depth != 16) {
        Fail("depth.png16.png", std::string("expected a single-channel 16-bit PNG, got a ") + ToString(h.format) +
                                    " of " + std::to_string(h.channels) + " channel(s) of " +
                                    std::to_string(h.bit_depth) + " bits");
      }
      s = {h.width, h.height};
      CheckSize(s, limits, "depth.png16.png");
      const double scale = depth.png16().scale_m();
      if (!std::isfinite(scale) || scale <= 0) {
        Fail("depth.png16.scale_m", "must be finite and > 0 (metres per unit, 0.001 for millimetres), got " + Num(scale));
      }
      return s;
    }
    default:
      Fail("depth", "no image (set raw_float32 or png16)");
  }
}

CameraIntrinsics CameraFromProto(const v1::CameraIntrinsics& c) {
  CameraIntrinsics K;
  K.fx = c.fx();
  K.fy = c.fy();
  K.cx = c.cx();
  K.cy = c.cy();
  K.width = static_cast<int>(std::min<std::uint32_t>(c.width(), 1u << 30));
  K.height = static_cast<int>(std::min<std::uint32_t>(c.height(), 1u << 30));
  K.distortion.assign(c.distortion().begin(), c.distortion().end());
  const std::pair<const char*, double> fields[] = {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}};
  for (const auto& [name, v] : fields) {
    CheckFinite(v, std::string("camera.") + name);
    if (name[0] == 'f' && v <= 0) Fail(std::string("camera.") + name, "must be > 0, got " + Num(v));
  }
  const std::size_t n = K.distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8) Fail("camera.distortion", "0, 4, 5 or 8 numbers, got " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) CheckFinite(K.distortion[i], "camera.distortion[" + std::to_string(i) + "]");
  return K;
}

// The arm: its model, tool and current joints. @pre has an arm.
void CheckArm(const v1::Arm& arm, const std::string& field) {
  if (arm.robot() != v1::ROBOT_UR5 && arm.robot() != v1::ROBOT_UR5E) {
    Fail(field + ".robot", "ROBOT_UR5 or ROBOT_UR5E, got " + std::to_string(arm.robot()));
  }
  if (arm.has_tool_m()) {
    CheckFinite(arm.tool_m(), field + ".tool_m");
    if (arm.tool_m() < 0 || arm.tool_m() > 0.5) Fail(field + ".tool_m", "must be in [0, 0.5] m, got " + Num(arm.tool_m()));
  }
  const int n = arm.current_joints_rad_size();
  if (n != 0 && n != 6) Fail(field + ".current_joints_rad", "6 joints or none, got " + std::to_string(n));
  for (int i = 0; i < n; ++i) CheckFinite(arm.current_joints_rad(i), field + ".current_joints_rad[" + std::to_string(i) + "]");
}

RobotModel RobotFromProto(const v1::Arm& arm) {
  Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
  X_FT.translation().z() = arm.has_tool_m() ? arm.tool_m() : 0.15;
  return RobotModel::FromName(arm.robot() == v1::ROBOT_UR5E ? "ur5e" : "ur5").WithTool(X_FT);
}

// Depth, camera and X_BC together, the depth of the colour image's size (when given), and the
// arm, which needs them: the fields DetectRequest and PlanGraspRequest share.
template <class Request>
void CheckGeometryAndArm(const Request& r, const RequestLimits& limits, const Size* colour) {
  const bool has_depth = r.has_depth(), has_camera = r.has_camera(), has_pose = r.has_x_bc();
  Size depth;
  if (has_depth) depth = CheckDepth(r.depth(), limits);
  if (has_depth != has_camera || has_depth != has_pose) {
    Fail(has_depth ? (has_camera ? "X_BC" : "camera") : (has_camera ? "camera" : "X_BC"),
         "depth, camera and X_BC go together: give all three or none");
  }
  if (has_depth) {
    CameraFromProto(r.camera());
    PoseFromProto(r.x_bc(), "X_BC");
    const Size k{r.camera().width(), r.camera().height()};
    if (!(k == depth)) Fail("camera", "the intrinsics are for " + k.Text() + " images, the depth is " + depth.Text());
    if (colour && !(depth == *colour)) Fail("depth", "the depth is " + depth.Text() + ", the colour image " + colour->Text());
  }
  if (r.has_arm()) {
    CheckArm(r.arm(), "arm");
    if (!has_depth) Fail("arm", "planning the joints needs depth, camera and X_BC");
  }
}

cv::Mat DecodeColour(const v1::ColorImage& image, const std::string& field) {
  if (image.format_case() == v1::ColorImage::kRawRgb8) {
    const v1::RawRgb8& raw = image.raw_rgb8();
    const cv::Mat rgb(static_cast<int>(raw.height()), static_cast<int>(raw.width()), CV_8UC3,
                      const_cast<char*>(raw.data().data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  }
  const std::string& bytes = image.encoded();
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(buffer, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {  // left empty: reported below
  }
  GRASPKIT_CHECK_DATA(!bgr.empty() && bgr.type() == CV_8UC3, field, ".encoded: the pixels do not decode");
  return bgr;
}

cv::Mat DecodeDepth(const v1::DepthImage& depth, std::vector<std::string>* warnings) {
  cv::Mat m;
  DepthReadOptions read;
  read.scale_name = "depth.png16.scale_m";
  if (depth.format_case() == v1::DepthImage::kRawFloat32) {
    const v1::RawDepth32f& raw = depth.raw_float32();
    m.create(static_cast<int>(raw.height()), static_cast<int>(raw.width()), CV_32FC1);
    std::memcpy(m.data, raw.data().data(), raw.data().size());  // little-endian, as the hosts we build for
    read.scale = 1.0;
  } else {
    const std::string& bytes = depth.png16().png();
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    cv::Mat units;
    try {
      units = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {  // left empty: reported below
    }
    GRASPKIT_CHECK_DATA(!units.empty() && units.type() == CV_16UC1, "depth.png16.png: the pixels do not decode");
    read.scale = depth.png16().scale_m();
    units.convertTo(m, CV_32F, read.scale);
  }
  const std::string warning = CheckDepthPlausible(CheckDepthImage(m), "depth", read);
  if (!warning.empty() && warnings) warnings->push_back(warning);
  return m;
}

// The proto's status enums are the pipeline's, shifted by one for UNSPECIFIED = 0: the
// conversions below add or subtract 1, which holds only while the orders agree.
constexpr bool StatusesLineUp() {
  constexpr auto o = [](ObjectStatus x) { return static_cast<int>(x) + 1; };
  constexpr auto p = [](motion::GraspPlanStatus x) { return static_cast<int>(x) + 1; };
  return o(ObjectStatus::kOk) == v1::OBJECT_STATUS_OK && o(ObjectStatus::kPoseOnly) == v1::OBJECT_STATUS_POSE_ONLY &&
         o(ObjectStatus::kNotFromAbove) == v1::OBJECT_STATUS_NOT_FROM_ABOVE &&
         o(ObjectStatus::kNoDescent) == v1::OBJECT_STATUS_NO_DESCENT && p(motion::GraspPlanStatus::kOk) == v1::PLAN_STATUS_OK &&
         p(motion::GraspPlanStatus::kNoDescent) == v1::PLAN_STATUS_NO_DESCENT;
}
static_assert(StatusesLineUp(), "ObjectStatus / GraspPlanStatus and the proto's enums are out of step");

void GraspToProto(const Grasp& g, v1::ImageGrasp* out) {
  out->set_x_px(g.x);
  out->set_y_px(g.y);
  out->set_w_px(g.w);
  out->set_h_px(g.h);
  out->set_theta_rad(g.theta);
  out->set_score(g.score);
}

Grasp GraspFromProto(const v1::ImageGrasp& g) {
  Grasp out;
  out.x = g.x_px();
  out.y = g.y_px();
  out.w = g.w_px();
  out.h = g.h_px();
  out.theta = g.theta_rad();
  out.score = g.score();
  return out;
}

void JointsToProto(const JointVector& q, google::protobuf::RepeatedField<double>* out) {
  out->Clear();
  for (int i = 0; i < 6; ++i) out->Add(q[i]);
}

JointVector JointsFromProto(const google::protobuf::RepeatedField<double>& q, const std::string& field) {
  if (q.size() != 6) Fail(field, "6 joints, got " + std::to_string(q.size()));
  JointVector out;
  for (int i = 0; i < 6; ++i) out[i] = q[i];
  return out;
}

// The checked depth, camera, X_BC and arm into `in` (CheckGeometryAndArm first).
template <class Request>
void DecodeGeometryAndArm(const Request& r, PipelineInput* in, std::vector<std::string>* warnings) {
  if (r.has_depth()) {
    in->camera = CameraFromProto(r.camera());
    in->X_BC = PoseFromProto(r.x_bc(), "X_BC");
    in->depth = DecodeDepth(r.depth(), warnings);
  }
  if (r.has_arm()) {
    in->robot = RobotFromProto(r.arm());
    if (r.arm().current_joints_rad_size() == 6) in->q_current = JointsFromProto(r.arm().current_joints_rad(), "arm");
  }
}

}  // namespace

GraspVariant VariantFromProto(int value) {
  switch (value) {
    case v1::VARIANT_UNSPECIFIED:
    case v1::VARIANT_FUSED: return GraspVariant::kFused;
    case v1::VARIANT_REFINED: return GraspVariant::kRefined;
    case v1::VARIANT_STAGE1: return GraspVariant::kStage1;
    case v1::VARIANT_SELECTED: return GraspVariant::kSelected;
    default: Fail("options.variant", "unknown value " + std::to_string(value));
  }
}

v1::Variant VariantToProto(GraspVariant v) {
  switch (v) {
    case GraspVariant::kStage1: return v1::VARIANT_STAGE1;
    case GraspVariant::kSelected: return v1::VARIANT_SELECTED;
    case GraspVariant::kFused: return v1::VARIANT_FUSED;
    case GraspVariant::kRefined: return v1::VARIANT_REFINED;
  }
  return v1::VARIANT_FUSED;
}

ObjectSource ObjectSourceFromProto(int value) {
  switch (value) {
    case v1::OBJECT_SOURCE_UNSPECIFIED:
    case v1::OBJECT_SOURCE_MASK: return ObjectSource::kMask;
    case v1::OBJECT_SOURCE_DEPTH: return ObjectSource::kDepth;
    default: Fail("options.objects", "unknown value " + std::to_string(value));
  }
}

v1::ObjectSource ObjectSourceToProto(ObjectSource s) {
  return s == ObjectSource::kDepth ? v1::OBJECT_SOURCE_DEPTH : v1::OBJECT_SOURCE_MASK;
}

void PoseToProto(const Eigen::Isometry3d& X, v1::Pose* out) {
  const Eigen::Vector3d& p = X.translation();
  out->mutable_position_m()->set_x(p.x());
  out->mutable_position_m()->set_y(p.y());
  out->mutable_position_m()->set_z(p.z());
  const Eigen::Quaterniond q(X.linear());
  out->mutable_orientation()->set_w(q.w());
  out->mutable_orientation()->set_x(q.x());
  out->mutable_orientation()->set_y(q.y());
  out->mutable_orientation()->set_z(q.z());
}

Eigen::Isometry3d PoseFromProto(const v1::Pose& pose, const std::string& field) {
  const Eigen::Vector3d p(pose.position_m().x(), pose.position_m().y(), pose.position_m().z());
  if (!p.allFinite()) Fail(field + ".position_m", "not finite");
  const v1::Quaternion& o = pose.orientation();
  Eigen::Quaterniond q(o.w(), o.x(), o.y(), o.z());
  const double norm = q.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3) {
    Fail(field + ".orientation", "not a unit quaternion (norm " + Num(norm) + ")");
  }
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = p;
  return X;
}

void CheckDetectRequest(const v1::DetectRequest& r, const RequestLimits& limits) {
  if (!r.has_rgb()) Fail("rgb", "required");
  const Size colour = CheckColour(r.rgb(), limits, "rgb");
  CheckGeometryAndArm(r, limits, &colour);
  if (r.has_background()) {
    const Size b = CheckColour(r.background(), limits, "background");
    if (!(b == colour)) Fail("background", "the background is " + b.Text() + ", the colour image " + colour.Text());
  }
  const GraspVariant variant = VariantFromProto(r.options().variant());
  const ObjectSource objects = ObjectSourceFromProto(r.options().objects());
  if (objects == ObjectSource::kDepth && !r.has_depth()) Fail("options.objects", "OBJECT_SOURCE_DEPTH needs depth");
  if (objects == ObjectSource::kDepth && variant == GraspVariant::kStage1) {
    Fail("options.objects", "OBJECT_SOURCE_DEPTH has nothing to do with VARIANT_STAGE1 (the image's top grasp)");
  }
  if (r.options().has_top() && r.options().top() > 1000) {
    Fail("options.top", "must be in [0, 1000], got " + std::to_string(r.options().top()));
  }
}

DetectCall DecodeDetectRequest(const v1::DetectRequest& r, const RequestLimits& limits) {
  CheckDetectRequest(r, limits);
  DetectCall call;
  call.choice.variant = VariantFromProto(r.options().variant());
  call.choice.objects = ObjectSourceFromProto(r.options().objects());
  call.choice.accurate = r.options().accurate();
  call.choice.top = r.options().has_top() ? static_cast<int>(r.options().top()) : 5;
  PipelineInput& in = call.input;
  in.bgr = DecodeColour(r.rgb(), "rgb");
  DecodeGeometryAndArm(r, &in, &call.warnings);
  if (r.has_background()) in.background = DecodeColour(r.background(), "background");
  CheckPipelineInput(in);
  return call;
}

PlanCall DecodePlanGraspRequest(const v1::PlanGraspRequest& r, const RequestLimits& limits) {
  if (!r.has_grasp()) Fail("grasp", "required");
  const v1::ImageGrasp& g = r.grasp();
  const std::pair<const char*, double> fields[] = {{"x_px", g.x_px()}, {"y_px", g.y_px()}, {"w_px", g.w_px()},
                                                   {"h_px", g.h_px()}, {"theta_rad", g.theta_rad()}, {"score", g.score()}};
  for (const auto& [name, v] : fields) CheckFinite(v, std::string("grasp.") + name);
  if (g.w_px() <= 0) Fail("grasp.w_px", "must be > 0, got " + Num(g.w_px()));
  if (g.h_px() <= 0) Fail("grasp.h_px", "must be > 0, got " + Num(g.h_px()));
  CheckGeometryAndArm(r, limits, nullptr);
  PlanCall call;
  call.grasp = GraspFromProto(g);
  PipelineInput& in = call.input;
  DecodeGeometryAndArm(r, &in, nullptr);
  in.bgr = in.depth.empty() ? cv::Mat::zeros(1, 1, CV_8UC3) : cv::Mat::zeros(in.depth.size(), CV_8UC3);
  CheckPipelineInput(in);
  return call;
}

v1::DetectRequest MakeDetectRequest(const PipelineInput& in, const DetectChoice& choice) {
  v1::DetectRequest r;
  const auto colour = [](const cv::Mat& bgr, v1::ColorImage* out) {
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    v1::RawRgb8* raw = out->mutable_raw_rgb8();
    raw->set_width(rgb.cols);
    raw->set_height(rgb.rows);
    raw->set_data(reinterpret_cast<const char*>(rgb.data), rgb.total() * 3);
  };
  colour(in.bgr, r.mutable_rgb());
  if (!in.depth.empty()) {
    const cv::Mat d = in.depth.isContinuous() ? in.depth : in.depth.clone();
    v1::RawDepth32f* raw = r.mutable_depth()->mutable_raw_float32();
    raw->set_width(d.cols);
    raw->set_height(d.rows);
    raw->set_data(reinterpret_cast<const char*>(d.data), d.total() * sizeof(float));
  }
  if (in.camera) {
    v1::CameraIntrinsics* c = r.mutable_camera();
    c->set_fx(in.camera->fx);
    c->set_fy(in.camera->fy);
    c->set_cx(in.camera->cx);
    c->set_cy(in.camera->cy);
    c->set_width(in.camera->width);
    c->set_height(in.camera->height);
    for (const double k : in.camera->distortion) c->add_distortion(k);
  }
  if (in.X_BC) PoseToProto(*in.X_BC, r.mutable_x_bc());
  if (in.robot) {
    v1::Arm* arm = r.mutable_arm();
    arm->set_robot(in.robot->name() == "ur5e" ? v1::ROBOT_UR5E : v1::ROBOT_UR5);
    arm->set_tool_m(in.robot->X_FT().translation().z());
    JointsToProto(in.q_current, arm->mutable_current_joints_rad());
  }
  if (!in.background.empty()) colour(in.background, r.mutable_background());
  v1::DetectOptions* o = r.mutable_options();
  o->set_variant(VariantToProto(choice.variant));
  o->set_objects(ObjectSourceToProto(choice.objects));
  o->set_accurate(choice.accurate);
  o->set_top(static_cast<std::uint32_t>(choice.top));
  return r;
}

void ObjectGraspToProto(const ObjectGrasp& o, v1::ObjectGrasp* out) {
  out->set_label(o.label);
  out->set_status(static_cast<v1::ObjectStatus>(static_cast<int>(o.status) + 1));
  out->set_reason(o.reason);
  if (o.grasp) GraspToProto(*o.grasp, out->mutable_grasp());
  if (o.stage1_grasp) GraspToProto(*o.stage1_grasp, out->mutable_stage1_grasp());
  out->set_theta1_rad(DegToRad(o.theta1_deg));
  if (o.theta2_deg) out->set_theta2_rad(DegToRad(*o.theta2_deg));
  out->set_theta_rad(DegToRad(o.theta_deg));
  out->set_fused(o.fused);
  if (o.theta3_deg) out->set_theta3_rad(DegToRad(*o.theta3_deg));
  out->set_refined(o.refined);
  out->set_mask_area_px(o.mask_area_px);
  if (o.box) {
    v1::ObjectBox* b = out->mutable_box();
    b->set_x_px(o.box->x);
    b->set_y_px(o.box->y);
    b->set_w_px(o.box->w);
    b->set_h_px(o.box->h);
    b->set_theta_rad(o.box->theta);
    b->set_score(o.box->score);
  }
  if (o.pose) {
    v1::GripperPose* p = out->mutable_pose();
    PoseToProto(o.pose->X_BG, p->mutable_x_bg());
    PoseToProto(o.pose->X_CG, p->mutable_x_cg());
    p->set_opening_m(o.pose->opening_m);
    p->set_jaw_m(o.pose->jaw_m);
    p->set_depth_m(o.pose->depth_m);
    p->set_depth_valid_pixels(o.pose->depth_valid_pixels);
  }
  if (o.plan) {
    v1::GraspPlan* p = out->mutable_plan();
    p->set_status(static_cast<v1::PlanStatus>(static_cast<int>(o.plan->status) + 1));
    p->set_reason(o.plan->reason);
    PoseToProto(o.plan->X_BT_pre, p->mutable_x_bt_pre());
    PoseToProto(o.plan->X_BT_grasp, p->mutable_x_bt_grasp());
    JointsToProto(o.plan->q_pre, p->mutable_pre_grasp_joints_rad());
    JointsToProto(o.plan->q_grasp, p->mutable_grasp_joints_rad());
    p->set_flipped(o.plan->flipped);
    p->set_raised(o.plan->raised);
  }
}

ObjectGrasp ObjectGraspFromProto(const v1::ObjectGrasp& o) {
  ObjectGrasp out;
  out.label = o.label();
  const int status = static_cast<int>(o.status()) - 1;
  if (status < static_cast<int>(ObjectStatus::kOk) || status > static_cast<int>(ObjectStatus::kNoDescent)) {
    Fail("object.status", "unknown value " + std::to_string(o.status()));
  }
  out.status = static_cast<ObjectStatus>(status);
  out.reason = o.reason();
  if (o.has_grasp()) out.grasp = GraspFromProto(o.grasp());
  if (o.has_stage1_grasp()) out.stage1_grasp = GraspFromProto(o.stage1_grasp());
  out.theta1_deg = RadToDeg(o.theta1_rad());
  if (o.has_theta2_rad()) out.theta2_deg = RadToDeg(o.theta2_rad());
  out.theta_deg = RadToDeg(o.theta_rad());
  out.fused = o.fused();
  if (o.has_theta3_rad()) out.theta3_deg = RadToDeg(o.theta3_rad());
  out.refined = o.refined();
  out.mask_area_px = o.mask_area_px();
  if (o.has_box()) {
    const v1::ObjectBox& b = o.box();
    out.box = RotatedBox{b.x_px(), b.y_px(), b.w_px(), b.h_px(), b.theta_rad(), b.score()};
  }
  if (o.has_pose()) {
    GripperPose p;
    p.X_BG = PoseFromProto(o.pose().x_bg(), "object.pose.X_BG");
    p.X_CG = PoseFromProto(o.pose().x_cg(), "object.pose.X_CG");
    p.opening_m = o.pose().opening_m();
    p.jaw_m = o.pose().jaw_m();
    p.depth_m = o.pose().depth_m();
    p.depth_valid_pixels = o.pose().depth_valid_pixels();
    out.pose = p;
  }
  if (o.has_plan()) {
    const v1::GraspPlan& p = o.plan();
    const int s = static_cast<int>(p.status()) - 1;
    if (s < static_cast<int>(motion::GraspPlanStatus::kOk) || s > static_cast<int>(motion::GraspPlanStatus::kNoDescent)) {
      Fail("object.plan.status", "unknown value " + std::to_string(p.status()));
    }
    motion::GraspPlan plan;
    plan.status = static_cast<motion::GraspPlanStatus>(s);
    plan.reason = p.reason();
    plan.X_BT_pre = PoseFromProto(p.x_bt_pre(), "object.plan.X_BT_pre");
    plan.X_BT_grasp = PoseFromProto(p.x_bt_grasp(), "object.plan.X_BT_grasp");
    plan.q_pre = JointsFromProto(p.pre_grasp_joints_rad(), "object.plan.pre_grasp_joints_rad");
    plan.q_grasp = JointsFromProto(p.grasp_joints_rad(), "object.plan.grasp_joints_rad");
    plan.flipped = p.flipped();
    plan.raised = p.raised();
    out.plan = plan;
  }
  return out;
}

void FillDetectResponse(const PipelineResult& r, int top, v1::DetectResponse* out) {
  for (const ObjectGrasp& o : r.objects) ObjectGraspToProto(o, out->add_objects());
  for (int i = 0; i < top && i < static_cast<int>(r.ranked.size()); ++i) GraspToProto(r.ranked[i], out->add_ranked());
  out->set_object_source(r.object_source);
  if (r.foreground_fraction) out->set_foreground_fraction(*r.foreground_fraction);
  v1::Timings* t = out->mutable_timings();
  t->set_model_ms(r.detection.model_ms);
  t->set_detect_ms(r.detection.total_ms);
  t->set_plan_ms(r.plan_ms);
  t->set_total_ms(r.total_ms);
}

PipelineResult ResultFromResponse(const v1::DetectResponse& response) {
  PipelineResult r;
  for (const v1::ObjectGrasp& o : response.objects()) r.objects.push_back(ObjectGraspFromProto(o));
  for (const v1::ImageGrasp& g : response.ranked()) r.ranked.push_back(GraspFromProto(g));
  r.object_source = response.object_source();
  if (response.has_foreground_fraction()) r.foreground_fraction = response.foreground_fraction();
  r.detection.model_ms = response.timings().model_ms();
  r.detection.total_ms = response.timings().detect_ms();
  r.plan_ms = response.timings().plan_ms();
  r.total_ms = response.timings().total_ms();
  return r;
}

}  // namespace graspkit::serve
