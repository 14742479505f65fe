#include "graspkit/sim/grasp_source.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "graspkit/core/angles.h"
#include "graspkit/core/camera.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_refinement.h"

namespace graspkit::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct RayHit {
  double z = 0.0;
  int object = -1;
};

// A vertical ray down onto the platform at (x, y): the first surface it meets.
std::optional<RayHit> SurfaceBelow(const Scene& scene, const Vector2d& xy) {
  const mjtNum pnt[3] = {xy.x(), xy.y(), scene.platform_top_z() + 0.25};
  const mjtNum vec[3] = {0, 0, -1};
  int geom = -1;
  const mjtNum dist = mj_ray(scene.model(), scene.data(), pnt, vec, nullptr, /*flg_static=*/1,
                             /*bodyexclude=*/-1, &geom);
  if (dist < 0) return std::nullopt;
  return RayHit{pnt[2] - dist, scene.ObjectOfGeom(geom)};
}

class OracleSource final : public GraspSource {
 public:
  explicit OracleSource(const OracleParams& p) : params_(p) {}
  std::string name() const override { return "oracle"; }
  std::vector<std::string> variants() const override { return {"oracle"}; }
  bool needs_image() const override { return false; }
  std::vector<GraspCandidate> Propose(const GraspQuery& query) override {
    GRASPKIT_CHECK_ARG(query.scene != nullptr, "grasp query without a scene");
    return {OracleGrasp(*query.scene, query.object, params_)};
  }

 private:
  OracleParams params_;
};

}  // namespace

std::unique_ptr<GraspSource> MakeOracleGraspSource(const OracleParams& params) {
  GRASPKIT_CHECK_ARG(std::isfinite(params.opening_margin_m) && params.opening_margin_m >= 0,
                     "oracle opening margin must be >= 0, got ", params.opening_margin_m);
  GRASPKIT_CHECK_ARG(std::isfinite(params.angle_offset_rad), "oracle angle offset must be finite");
  return std::make_unique<OracleSource>(params);
}

GraspCandidate OracleGrasp(const Scene& scene, int object, const OracleParams& params) {
  GRASPKIT_CHECK_ARG(object >= 0 && object < scene.num_objects(), "object index ", object,
                     " out of range (the scene has ", scene.num_objects(), " objects)");
  GRASPKIT_CHECK_ARG(std::isfinite(params.closing_rotation_rad) && std::isfinite(params.centre_shift_m),
                     "oracle closing rotation and centre shift must be finite, got ", params.closing_rotation_rad,
                     " and ", params.centre_shift_m);
  const Vector3d axis =
      Eigen::AngleAxisd(params.closing_rotation_rad, Vector3d::UnitZ()) * scene.ObjectLongAxis(object);
  const Vector3d closing(-axis.y(), axis.x(), 0.0);
  const Vector3d com = scene.ObjectCom(object) + params.centre_shift_m * axis;

  // The object's extent along the closing line through the centre of mass, from the camera's
  // side (vertical rays). The grasp is centred between the two sides, so that both jaws touch
  // together, as a detector's rectangle would be; for a symmetric section that is the centre of
  // mass itself.
  constexpr double kStep = 0.002;
  double s_min = 1e9, s_max = -1e9;
  for (double s = -0.12; s <= 0.12 + 1e-9; s += kStep) {
    const std::optional<RayHit> hit = SurfaceBelow(scene, com.head<2>() + s * closing.head<2>());
    if (hit && hit->object == object) {
      s_min = std::min(s_min, s);
      s_max = std::max(s_max, s);
    }
  }
  GRASPKIT_CHECK_DATA(s_max >= s_min, "the camera's rays do not meet '", scene.object_name(object),
                      "' across its centre of mass");
  // Refine both edges by bisection to well below a millimetre: an off-centre grasp lets one
  // jaw touch first and push.
  auto on_object = [&](double s) {
    const std::optional<RayHit> hit = SurfaceBelow(scene, com.head<2>() + s * closing.head<2>());
    return hit && hit->object == object;
  };
  auto refine = [&](double inside, double outside) {
    for (int k = 0; k < 16; ++k) {
      const double mid = (inside + outside) / 2;
      (on_object(mid) ? inside : outside) = mid;
    }
    return (inside + outside) / 2;
  };
  s_min = refine(s_min, s_min - kStep);
  s_max = refine(s_max, s_max + kStep);
  const double s_centre = (s_min + s_max) / 2;
  const double reach = (s_max - s_min) / 2;
  const Eigen::Vector2d xy = com.head<2>() + s_centre * closing.head<2>();
  // The seen surface there (the platform when a gap lies there, as between pliers handles).
  const std::optional<RayHit> top = SurfaceBelow(scene, xy);
  GRASPKIT_CHECK_DATA(top.has_value(), "no surface below the grasp centre of '", scene.object_name(object),
                      "'");

  const CameraIntrinsics& K = scene.camera();
  const Eigen::Isometry3d X_CB = scene.X_BC().inverse();
  const Vector3d p_C = X_CB * Vector3d(xy.x(), xy.y(), top->z);
  GRASPKIT_CHECK_DATA(p_C.z() > 0, "'", scene.object_name(object), "' is behind the camera");
  const Vector2d px = Project(K, p_C);
  GRASPKIT_CHECK_DATA(px.x() >= 0 && px.x() <= K.width - 1 && px.y() >= 0 && px.y() <= K.height - 1, "'",
                      scene.object_name(object), "' is outside the camera's view (pixel ", px.x(), ", ",
                      px.y(), ")");
  const Vector3d c_C = X_CB.linear() * closing;
  GraspCandidate g;
  g.variant = "oracle";
  g.grasp.x = px.x();
  g.grasp.y = px.y();
  g.grasp.theta = WrapHalfPi(std::atan2(-c_C.y(), c_C.x()) + params.angle_offset_rad);
  g.grasp.w = (2.0 * reach + params.opening_margin_m) * K.fx / p_C.z();
  g.grasp.h = scene.params().gripper.jaw_m * K.fy / p_C.z();
  g.grasp.score = 1.0;
  g.depth_m = p_C.z();
  return g;
}

namespace {

class DetectorSource final : public GraspSource {
 public:
  explicit DetectorSource(DetectorSourceParams p) : params_(std::move(p)) {}
  std::string name() const override { return "detector"; }
  std::vector<std::string> variants() const override {
    std::vector<std::string> v;
    if (params_.with_oracle) v.push_back("oracle");
    v.push_back("stage1");
    if (params_.has_stage2) v.push_back("fused");
    if (params_.has_stage2) v.push_back("refined");
    return v;
  }
  bool needs_image() const override { return true; }
  std::vector<GraspCandidate> Propose(const GraspQuery& query) override {
    GRASPKIT_CHECK_ARG(query.scene != nullptr && query.frame != nullptr,
                       "the detector needs the rendered frame");
    GRASPKIT_CHECK_ARG(query.object >= 0 && query.object < query.scene->num_objects(), "object index ",
                       query.object, " out of range");
    std::vector<GraspCandidate> candidates;
    if (params_.with_oracle) {
      try {
        candidates.push_back(OracleGrasp(*query.scene, query.object));
      } catch (const DataError& e) {
        candidates.push_back({"oracle", Grasp{}, std::nullopt, e.what()});
      }
    }
    DetectorOutput out;
    try {
      out = params_.detect(*query.frame);
      GRASPKIT_CHECK_DATA(!params_.has_stage2 || out.fused.has_value(), "the detector gave no fused (stage 2) grasps");
    } catch (const std::exception& e) {
      // This frame's detection failed: its variants lose their trials, the oracle keeps its own.
      for (const std::string& variant : variants()) {
        if (variant != "oracle") candidates.push_back({variant, Grasp{}, std::nullopt, e.what()});
      }
      return candidates;
    }
    auto add = [&](const char* variant, const std::vector<Grasp>& ranked) {
      const std::optional<Grasp> g =
          PickGraspOnObject(ranked, *query.frame, query.object, params_.pick, params_.keep_fraction);
      if (g) {
        candidates.push_back({variant, *g, std::nullopt, {}});
      } else {
        candidates.push_back({variant, Grasp{}, std::nullopt,
                              "the detector (" + std::string(variant) + ", " + std::to_string(ranked.size()) +
                                  " grasps) found no grasp centred on '" +
                                  query.scene->object_name(query.object) + "'"});
      }
    };
    add("stage1", out.stage1);
    if (params_.has_stage2) {
      add("fused", *out.fused);
      // The fused grasp refined on the object's mask (core/grasp_refinement.h): the mask's
      // closing direction where it agrees with the fused angle, centred on the object's chord.
      GraspCandidate c = candidates.back();
      c.variant = "refined";
      if (c.failure.empty()) {
        const RenderedFrame& frame = *query.frame;
        const int object = query.object;
        PixelMoments moments;
        for (int v = 0; v < frame.height; ++v) {
          for (int u = 0; u < frame.width; ++u) {
            if (frame.ObjectAt(u, v) == object) moments.Add(u, v);
          }
        }
        c.grasp = RefineOnMask(c.grasp, moments, [&](double u, double v) { return frame.ObjectAt(u, v) == object; },
                               params_.refine_tolerance_deg)
                      .grasp;
      }
      candidates.push_back(std::move(c));
    }
    return candidates;
  }

 private:
  DetectorSourceParams params_;
};

// Whether a grasp's rounded centre lies on label `object + 1` of the frame's segmentation.
bool CentredOnObject(const Grasp& g, const RenderedFrame& frame, int object) {
  return g.IsFinite() && frame.ObjectAt(g.x, g.y) == object;
}

}  // namespace

std::optional<Grasp> BestGraspOnObject(const std::vector<Grasp>& ranked, const RenderedFrame& frame,
                                       int object) {
  std::optional<Grasp> best;
  for (const Grasp& g : ranked) {
    if (CentredOnObject(g, frame, object) && (!best || g.score > best->score)) best = g;
  }
  return best;
}

GraspPick ParseGraspPick(const std::string& name) {
  if (name == "score") return GraspPick::kBestScore;
  if (name == "centroid") return GraspPick::kNearCentroid;
  throw std::invalid_argument("unknown grasp pick '" + name + "' (score or centroid)");
}

std::string ToString(GraspPick pick) { return pick == GraspPick::kBestScore ? "score" : "centroid"; }

std::optional<Grasp> PickGraspOnObject(const std::vector<Grasp>& ranked, const RenderedFrame& frame, int object,
                                       GraspPick pick, double keep_fraction) {
  GRASPKIT_CHECK_ARG(keep_fraction > 0 && keep_fraction <= 1, "keep fraction must be in (0, 1], got ",
                     keep_fraction);
  const std::optional<Grasp> best = BestGraspOnObject(ranked, frame, object);
  if (!best || pick == GraspPick::kBestScore) return best;
  // The centroid of the object's pixels: where a grasp balances the object best that the image
  // alone can tell (the centre of mass of a uniform object seen from above).
  double su = 0, sv = 0;
  long n = 0;
  const auto label = static_cast<std::uint8_t>(object + 1);
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      if (frame.segmentation[static_cast<size_t>(v) * frame.width + u] != label) continue;
      su += u;
      sv += v;
      ++n;
    }
  }
  const double cu = su / static_cast<double>(n), cv = sv / static_cast<double>(n);
  std::optional<Grasp> chosen;
  double chosen_d2 = 0;
  for (const Grasp& g : ranked) {
    if (g.score < keep_fraction * best->score || !CentredOnObject(g, frame, object)) continue;
    const double d2 = (g.x - cu) * (g.x - cu) + (g.y - cv) * (g.y - cv);
    if (!chosen || d2 < chosen_d2 || (d2 == chosen_d2 && g.score > chosen->score)) {
      chosen = g;
      chosen_d2 = d2;
    }
  }
  return chosen;
}

std::unique_ptr<GraspSource> MakeDetectorGraspSource(const DetectorSourceParams& params) {
  GRASPKIT_CHECK_ARG(
      static_cast<bool>(params.detect), "no detector backend for model '", params.model.string(),
      "': DetectorSourceParams::detect is empty (the command line fills it from graspkit::nets)");
  GRASPKIT_CHECK_ARG(params.keep_fraction > 0 && params.keep_fraction <= 1, "keep fraction must be in (0, 1], got ",
                     params.keep_fraction);
  return std::make_unique<DetectorSource>(params);
}

}  // namespace graspkit::sim
