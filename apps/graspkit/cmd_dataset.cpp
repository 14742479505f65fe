// graspkit dataset stats / to-pred / masks, graspkit draw, graspkit score.
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/data/cornell.h"
#include "graspkit/data/dataset_stats.h"
#include "graspkit/vision/draw.h"
#include "graspkit/vision/object_masks.h"

namespace graspkit::cli {
namespace {

// {"min", "mean", "max"}, nulls for an empty sample.
nlohmann::json RangeJson(const SampleSummary& s) {
  if (s.count == 0) return {{"min", nullptr}, {"mean", nullptr}, {"max", nullptr}};
  return {{"min", s.min}, {"mean", s.mean}, {"max", s.max}};
}

void RegisterStats(CLI::App& dataset) {
  auto* cmd = dataset.add_subcommand("stats", "Count images and rectangles of a Cornell folder");
  auto dir = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("DIR", *dir, "Cornell root (folders 01..10) or a flat folder of samples")->required();
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->callback([dir, json] {
    const CornellStats st = ComputeCornellStats(ScanCornell(*dir));
    if (*json) {
      PrintJson({{"images", st.images},
                 {"with_depth", st.with_depth},
                 {"positive", st.positive},
                 {"negative", st.negative},
                 {"skipped_nan", st.skipped_nan},
                 {"per_image", RangeJson(st.positives_per_image)},
                 {"w_px", RangeJson(st.w_px)},
                 {"h_px", RangeJson(st.h_px)},
                 {"theta_deg", RangeJson(st.theta_deg)}});
      return;
    }
    std::printf("%-22s %ld (%ld with depth)\n", "images", st.images, st.with_depth);
    std::printf("%-22s %ld\n%-22s %ld\n%-22s %ld\n", "positive rectangles", st.positive, "negative rectangles",
                st.negative, "skipped (NaN corners)", st.skipped_nan);
    std::printf("%-22s %8s %8s %8s\n", "", "min", "mean", "max");
    auto row = [](const char* name, const SampleSummary& s) {
      std::printf("%-22s %8.1f %8.1f %8.1f\n", name, s.min, s.mean, s.max);
    };
    row("positives per image", st.positives_per_image);
    row("w (opening) px", st.w_px);
    row("h (jaw) px", st.h_px);
    row("theta deg", st.theta_deg);
  });
}

void RegisterToPred(CLI::App& dataset) {
  auto* cmd = dataset.add_subcommand(
      "to-pred", "Write a folder's positive labels as a prediction file (for checking `score`, or as a baseline)");
  struct Opts {
    std::string dir, out, shift = "0 0";
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_option("DIR", o->dir, "Cornell folder")->required();
  cmd->add_option("-o,--out", o->out, "PRED.json to write")->required();
  cmd->add_option("--shift", o->shift, "\"dx dy\": move every rectangle by this many pixels");
  cmd->callback([o] {
    const std::vector<double> shift = ParseNumbers(o->shift, "--shift", 2, "\"dx dy\" in pixels");
    CheckOutputFile(o->out);
    const double dx = shift[0], dy = shift[1];
    Predictions pred;
    long rectangles = 0;
    for (const CornellSample& s : ScanCornell(o->dir)) {
      std::vector<Grasp>& list = pred[s.name];
      for (Grasp g : LoadLabels(s).positive) list.push_back({g.x + dx, g.y + dy, g.w, g.h, g.theta});
      rectangles += static_cast<long>(list.size());
    }
    WriteTextFileAtomic(o->out, PredictionsToJson(pred).dump(1) + "\n");
    if (o->json) {
      PrintJson({{"output", o->out}, {"images", pred.size()}, {"grasps", rectangles}});
    } else {
      std::printf("wrote %zu image(s), %ld grasp(s) to %s\n", pred.size(), rectangles, o->out.c_str());
    }
  });
}

// The pcdNNNNr.png images of a folder (not its sub-folders), by id.
std::vector<std::filesystem::path> MaskImages(const std::filesystem::path& dir) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(std::filesystem::is_directory(dir, ec), "not a folder: ", dir.string());
  std::vector<std::pair<int, std::filesystem::path>> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const int id = CornellIdFromName(name);
    if (id >= 0 && name.size() == 12 && name.compare(7, 5, "r.png") == 0 && entry.is_regular_file(ec)) {
      found.emplace_back(id, entry.path());
    }
  }
  GRASPKIT_CHECK_DATA(!found.empty(), dir.string(), ": no pcdNNNNr.png image");
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> images;
  for (const auto& [id, path] : found) images.push_back(path);
  return images;
}

// Instance labels as a 16-bit PNG (0 = background), readable by any image viewer or cv::imread.
cv::Mat Labels16(const vision::ObjectMasks& m) {
  cv::Mat out;
  m.labels.convertTo(out, CV_16U);
  return out;
}

void RegisterMasks(CLI::App& dataset) {
  auto* cmd = dataset.add_subcommand(
      "masks",
      "Object masks for stage 2's labels: what stands above the table (depth), or differs from it (colour)");
  struct Opts {
    std::string dir, out, method = "depth";
    double height_mm = 0.0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("DIR", o->dir,
                  "Folder of pcdNNNNr.png images, with pcdNNNNd.tiff depth (Cornell's, metres)")
      ->required();
  cmd->add_option(
         "-o,--out", o->out,
         "Folder for pcdNNNNmask.png (16-bit instance labels, 0 = background) and pcdNNNNoverlay.png")
      ->required();
  cmd->add_option(
         "--method", o->method,
         "depth: images without depth are skipped; colour; both: depth masks, with the colour masks "
         "(pcdNNNNcolourmask.png) and their IoU against them, and colour masks where there is no depth")
      ->check(CLI::IsMember({"depth", "colour", "both"}));
  cmd->add_option("--height-mm", o->height_mm,
                  "Object pixels stand more than this above the table, mm (default 2.5)")
      ->check(Positive());
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const std::vector<std::filesystem::path> images = MaskImages(o->dir);
    PrepareOutputFolder("-o", o->out);
    const std::filesystem::path out(o->out);
    vision::TablePlaneParams plane = vision::CornellTablePlaneParams();
    if (o->height_mm > 0) plane.height_threshold_m = o->height_mm / 1000.0;
    const vision::ColourMaskParams colour;
    const bool want_depth = o->method != "colour", want_colour = o->method != "depth";

    nlohmann::json per_image = nlohmann::json::array(), skipped = nlohmann::json::array(),
                   failed = nlohmann::json::array();
    int by_depth = 0, by_colour = 0, objects = 0, iou_images = 0;
    double iou_sum = 0.0;
    std::vector<std::string> iou_lines;
    for (const std::filesystem::path& rgb : images) {
      const std::string name = rgb.filename().string().substr(0, 7);
      const std::filesystem::path depth = rgb.parent_path() / (name + "d.tiff");
      std::error_code ec;
      const bool has_depth = std::filesystem::exists(depth, ec);
      if (!want_colour && !has_depth) {
        skipped.push_back(name);
        continue;
      }
      try {
        const cv::Mat bgr = ReadRgbImage(rgb);
        nlohmann::json row = {{"image", name}};
        std::optional<vision::ObjectMasks> by_plane, by_hue;
        if (want_depth && has_depth) {
          by_plane = vision::ObjectMasksFromDepth(ReadDepthImage(depth, bgr.size()), plane);
        }
        if (want_colour) by_hue = vision::ObjectMasksFromColour(bgr, colour);
        const vision::ObjectMasks& primary = by_plane ? *by_plane : *by_hue;
        WriteImageAtomic(out / (name + "mask.png"), Labels16(primary));
        WriteImageAtomic(out / (name + "overlay.png"), vision::MaskOverlay(bgr, primary));
        row["method"] = by_plane ? "depth" : "colour";
        row["objects"] = primary.count;
        row["areas_px"] = primary.areas_px;
        if (by_plane) row["plane_inlier_fraction"] = by_plane->plane->inlier_fraction;
        if (by_plane && by_hue) {
          WriteImageAtomic(out / (name + "colourmask.png"), Labels16(*by_hue));
          WriteImageAtomic(out / (name + "colouroverlay.png"), vision::MaskOverlay(bgr, *by_hue));
          const double iou = vision::MaskIoU(by_hue->labels, by_plane->labels);
          row["colour_objects"] = by_hue->count;
          row["colour_iou"] = iou;
          iou_sum += iou;
          ++iou_images;
          char line[128];
          std::snprintf(line, sizeof line, "%s  depth %d object(s), colour %d, colour IoU %.3f", name.c_str(),
                        by_plane->count, by_hue->count, iou);
          iou_lines.push_back(line);
        }
        (by_plane ? by_depth : by_colour) += 1;
        objects += primary.count;
        per_image.push_back(row);
      } catch (const DataError& e) {  // this image's data: report it, go on with the others
        std::fprintf(stderr, "graspkit: warning: %s: %s\n", name.c_str(), OneLine(e.what()).c_str());
        failed.push_back({{"image", name}, {"reason", OneLine(e.what())}});
      }
    }
    GRASPKIT_CHECK_DATA(by_depth + by_colour > 0 || !failed.empty(), o->dir,
                        ": no image has depth (pcdNNNNd.tiff); --method colour masks images without it");
    GRASPKIT_CHECK_DATA(by_depth + by_colour > 0, o->dir, ": no image could be masked; ",
                        failed[0]["image"].get<std::string>(), ": ", failed[0]["reason"].get<std::string>());
    const double mean_iou = iou_images > 0 ? iou_sum / iou_images : 0.0;
    if (o->json) {
      PrintJson({{"output", o->out},
                 {"method", o->method},
                 {"images", images.size()},
                 {"by_depth", by_depth},
                 {"by_colour", by_colour},
                 {"objects", objects},
                 {"skipped_no_depth", skipped},
                 {"failed", failed},
                 {"mean_colour_iou", iou_images > 0 ? nlohmann::json(mean_iou) : nlohmann::json(nullptr)},
                 {"iou_images", iou_images},
                 {"per_image", per_image}});
      return;
    }
    for (const std::string& line : iou_lines) std::printf("%s\n", line.c_str());
    std::printf(
        "masked %d of %zu image(s) (%d by depth, %d by colour; %zu skipped: no depth; %zu failed), %d "
        "object(s), to %s",
        by_depth + by_colour, images.size(), by_depth, by_colour, skipped.size(), failed.size(), objects,
        o->out.c_str());
    if (iou_images > 0) {
      std::printf("; colour vs depth mask IoU: mean %.3f over %d image(s)", mean_iou, iou_images);
    }
    std::printf("\n");
  });
}

}  // namespace

void RegisterDataset(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "Inspect Cornell grasping data");
  dataset->require_subcommand(1);
  RegisterStats(*dataset);
  RegisterToPred(*dataset);
  RegisterMasks(*dataset);
}

void RegisterDraw(CLI::App& app) {
  auto* cmd = app.add_subcommand("draw", "Draw grasp rectangles: red jaw plates, blue opening");
  struct Opts {
    std::string rgb, labels, out;
    int thickness = 2;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("RGB", o->rgb, "Image")->required();
  cmd->add_option("LABELS", o->labels, "Cornell cpos/cneg .txt, or a .json array of grasps")->required();
  cmd->add_option("-o,--out", o->out, "Output image (.png)")->required();
  cmd->add_option("--thickness", o->thickness, "Line thickness, pixels")->check(IntRange(1, 20));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    CheckImageOutput("-o", o->out);
    CheckOutputFile(o->out);
    cv::Mat image = ReadRgbImage(o->rgb);
    std::vector<Grasp> grasps;
    int skipped = 0;
    if (std::filesystem::path(o->labels).extension() == ".json") {
      grasps = GraspListFromJson(ReadJsonFile(o->labels), o->labels);
    } else {
      RectangleFile file = ReadCornellRectangles(o->labels);
      grasps = std::move(file.grasps);
      skipped = file.skipped_nan;
    }
    DrawStyle style;
    style.thickness_px = o->thickness;
    DrawGrasps(image, grasps, style);
    WriteImageAtomic(o->out, image);
    if (o->json) {
      PrintJson({{"output", o->out}, {"drawn", grasps.size()}, {"skipped_nan", skipped}});
    } else {
      std::printf("drew %zu rectangle(s) (%d skipped: NaN) to %s\n", grasps.size(), skipped, o->out.c_str());
    }
  });
}

void RegisterScore(CLI::App& app) {
  auto* cmd = app.add_subcommand("score", "Score ranked grasp predictions with the rectangle metric (eq 12)");
  struct Opts {
    std::string pred;
    std::vector<std::string> data;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--pred", o->pred, "PRED.json: {\"pcd0100\": [{\"x\",\"y\",\"w\",\"h\",\"theta_deg\"}, ...], ...}")
      ->required();
  cmd->add_option("--data", o->data,
                  "Cornell folders with the ground truth, pooled (a sample name may appear in one of them only)")
      ->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const Predictions pred = PredictionsFromJson(ReadJsonFile(o->pred), o->pred);
    const std::vector<CornellSample> samples =
        ScanCornellFolders(std::vector<std::filesystem::path>(o->data.begin(), o->data.end()));
    const RectangleMetricAccumulator acc = ScorePredictions(pred, samples, o->pred);
    const int unpredicted = acc.unpredicted(), no_ground_truth = acc.no_ground_truth();
    std::string folders;
    for (const std::string& d : o->data) folders += (folders.empty() ? "" : ", ") + d;
    GRASPKIT_CHECK_DATA(acc.images() > 0, folders, ": no image with ground truth to score");
    if (o->json) {
      PrintJson({{"images", acc.images()},
                 {"accuracy", acc.AccuracyTable()},
                 {"unpredicted", unpredicted},
                 {"skipped_no_ground_truth", no_ground_truth}});
      return;
    }
    std::printf("images scored: %d (%d of them without a prediction, counted wrong; %d without ground truth, skipped)\n",
                acc.images(), unpredicted, no_ground_truth);
    std::printf("%-10s %s\n", "Jaccard >", "top-1 accuracy (|dtheta| < 30 deg)");
    for (const auto& [j, a] : acc.AccuracyTable()) std::printf("%-10s %.4f\n", j.c_str(), a);
  });
}

}  // namespace graspkit::cli
