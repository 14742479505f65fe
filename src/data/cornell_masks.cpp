#include "graspkit/data/cornell_masks.h"

#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/data/cornell.h"
#include "graspkit/vision/image_io.h"

namespace graspkit {
namespace fs = std::filesystem;

MaskMethod ParseMaskMethod(const std::string& name) {
  if (name == "depth") return MaskMethod::kDepth;
  if (name == "colour") return MaskMethod::kColour;
  if (name == "both") return MaskMethod::kBoth;
  throw std::invalid_argument("unknown mask method \"" + name + "\" (depth, colour or both)");
}

std::string MaskMethodName(MaskMethod method) {
  switch (method) {
    case MaskMethod::kDepth:
      return "depth";
    case MaskMethod::kColour:
      return "colour";
    case MaskMethod::kBoth:
      return "both";
  }
  return "unknown";
}

namespace {

// Instance labels as a 16-bit PNG (0 = background), readable by any image viewer or cv::imread.
cv::Mat Labels16(const vision::ObjectMasks& m) {
  cv::Mat out;
  m.labels.convertTo(out, CV_16U);
  return out;
}

void WriteMasks(const fs::path& out_dir, const std::string& prefix, const cv::Mat& bgr,
                const vision::ObjectMasks& m) {
  WriteImageAtomic(out_dir / (prefix + "mask.png"), Labels16(m));
  WriteImageAtomic(out_dir / (prefix + "overlay.png"), vision::MaskOverlay(bgr, m));
}

}  // namespace

CornellMasksReport MaskCornellImages(const std::vector<fs::path>& images, const fs::path& out_dir,
                                     const CornellMaskParams& params) {
  const bool want_depth = params.method != MaskMethod::kColour;
  const bool want_colour = params.method != MaskMethod::kDepth;
  CornellMasksReport report;
  report.images = static_cast<int>(images.size());
  double iou_sum = 0.0;
  for (const fs::path& rgb : images) {
    const std::string name = rgb.filename().string().substr(0, 7);
    const fs::path depth = rgb.parent_path() / (name + "d.tiff");
    std::error_code ec;
    const bool has_depth = fs::exists(depth, ec);
    if (!want_colour && !has_depth) {
      report.skipped_no_depth.push_back(name);
      continue;
    }
    try {
      const cv::Mat bgr = ReadRgbImage(rgb);
      std::optional<vision::ObjectMasks> by_plane, by_hue;
      if (want_depth && has_depth) {
        by_plane = vision::ObjectMasksFromDepth(ReadDepthImage(depth, bgr.size()), params.plane);
      }
      if (want_colour) by_hue = vision::ObjectMasksFromColour(bgr, params.colour);
      const vision::ObjectMasks& primary = by_plane ? *by_plane : *by_hue;
      WriteMasks(out_dir, name, bgr, primary);
      ImageMasksReport row;
      row.image = name;
      row.method = by_plane ? MaskMethod::kDepth : MaskMethod::kColour;
      row.objects = primary.count;
      row.areas_px = primary.areas_px;
      if (by_plane) row.plane_inlier_fraction = by_plane->plane->inlier_fraction;
      if (by_plane && by_hue) {
        WriteMasks(out_dir, name + "colour", bgr, *by_hue);
        row.colour_objects = by_hue->count;
        row.colour_iou = vision::MaskIoU(by_hue->labels, by_plane->labels);
        iou_sum += *row.colour_iou;
        ++report.iou_images;
      }
      (by_plane ? report.by_depth : report.by_colour) += 1;
      report.objects += primary.count;
      report.masked.push_back(std::move(row));
    } catch (const DataError& e) {  // this image's data: report it, go on with the others
      report.failed.push_back({name, OneLine(e.what())});
    }
  }
  if (report.iou_images > 0) report.mean_colour_iou = iou_sum / report.iou_images;
  return report;
}

nlohmann::json CornellMasksReportToJson(const CornellMasksReport& r) {
  nlohmann::json rows = nlohmann::json::array(), failed = nlohmann::json::array();
  for (const ImageMasksReport& m : r.masked) {
    nlohmann::json row = {{"image", m.image},
                          {"method", MaskMethodName(m.method)},
                          {"objects", m.objects},
                          {"areas_px", m.areas_px}};
    if (m.plane_inlier_fraction) row["plane_inlier_fraction"] = *m.plane_inlier_fraction;
    if (m.colour_iou) {
      row["colour_objects"] = *m.colour_objects;
      row["colour_iou"] = *m.colour_iou;
    }
    rows.push_back(std::move(row));
  }
  for (const ImageMaskFailure& f : r.failed) failed.push_back({{"image", f.image}, {"reason", f.reason}});
  return {{"images", r.images},
          {"by_depth", r.by_depth},
          {"by_colour", r.by_colour},
          {"objects", r.objects},
          {"skipped_no_depth", r.skipped_no_depth},
          {"failed", failed},
          {"mean_colour_iou", r.iou_images > 0 ? nlohmann::json(r.mean_colour_iou) : nlohmann::json(nullptr)},
          {"iou_images", r.iou_images},
          {"per_image", rows}};
}

std::string FormatCornellMasksReport(const CornellMasksReport& r, const std::string& out_dir) {
  std::string text;
  for (const ImageMasksReport& m : r.masked) {
    if (!m.colour_iou) continue;
    Appendf(&text, "%s  depth %d object(s), colour %d, colour IoU %.3f\n", m.image.c_str(), m.objects,
            *m.colour_objects, *m.colour_iou);
  }
  Appendf(&text,
          "masked %zu of %d image(s) (%d by depth, %d by colour; %zu skipped: no depth; %zu failed), %d "
          "object(s), to %s",
          r.masked.size(), r.images, r.by_depth, r.by_colour, r.skipped_no_depth.size(), r.failed.size(), r.objects,
          out_dir.c_str());
  if (r.iou_images > 0) {
    Appendf(&text, "; colour vs depth mask IoU: mean %.3f over %d image(s)", r.mean_colour_iou, r.iou_images);
  }
  return text + "\n";
}

}  // namespace graspkit
