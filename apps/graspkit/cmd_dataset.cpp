// graspkit dataset stats / to-pred / masks, graspkit draw, graspkit score.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/data/cornell.h"
#include "graspkit/data/cornell_masks.h"
#include "graspkit/data/dataset_stats.h"
#include "graspkit/vision/draw.h"

namespace graspkit::cli {
namespace {

void RegisterStats(CLI::App& dataset) {
  auto* cmd = dataset.add_subcommand("stats", "Count the images and rectangles of a Cornell folder");
  struct Opts {
    std::string dir;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("DIR", o->dir, "Cornell root (folders 01..10) or a flat folder of samples")->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const CornellStats st = ComputeCornellStats(ScanCornell(o->dir));
    PrintReport(o->json, CornellStatsToJson(st), FormatCornellStats(st));
  });
}

void RegisterToPred(CLI::App& dataset) {
  auto* cmd = dataset.add_subcommand(
      "to-pred",
      "Write a folder's positive labels as a prediction file (to check `score`, or as a baseline)");
  struct Opts {
    std::string dir, out, shift = "0 0";
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("DIR", o->dir, "Cornell folder")->required();
  cmd->add_option("-o,--out", o->out, "PRED.json to write")->required();
  cmd->add_option("--shift", o->shift, "\"dx dy\": move every rectangle by this many pixels");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const std::vector<double> shift = ParseNumbers(o->shift, "--shift", 2, "\"dx dy\" in pixels");
    CheckOutputFile(o->out);
    const Predictions pred = LabelsAsPredictions(ScanCornell(o->dir), shift[0], shift[1]);
    const size_t grasps = CountGrasps(pred);
    WriteFileAtomic(o->out, PredictionsToJson(pred).dump(1) + "\n");
    if (o->json) return PrintJson({{"output", o->out}, {"images", pred.size()}, {"grasps", grasps}});
    std::printf("wrote %zu image(s), %zu grasp(s) to %s\n", pred.size(), grasps, o->out.c_str());
  });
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
  cmd->add_option("-o,--out", o->out,
                  "Folder for pcdNNNNmask.png (16-bit labels, 0 = background) and overlays")
      ->required();
  cmd->add_option("--method", o->method,
                  "depth (images without depth are skipped), colour, or both: depth masks with the colour "
                  "ones beside them and their IoU (default depth)")
      ->check(CLI::IsMember({"depth", "colour", "both"}));
  cmd->add_option("--height-mm", o->height_mm,
                  "Objects stand more than this above the table, mm (default 2.5)")
      ->check(Positive());
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const std::vector<std::filesystem::path> images = ListCornellImages(o->dir);
    PrepareOutputFolder("-o", o->out);
    CornellMaskParams params;
    params.method = ParseMaskMethod(o->method);
    if (o->height_mm > 0) params.plane.height_threshold_m = o->height_mm / 1000.0;
    const CornellMasksReport r = MaskCornellImages(images, o->out, params);
    for (const ImageMaskFailure& f : r.failed) PrintWarnings({f.image + ": " + f.reason});
    GRASPKIT_CHECK_DATA(!r.masked.empty() || !r.failed.empty(), o->dir,
                        ": no image has depth (pcdNNNNd.tiff); --method colour masks images without it");
    GRASPKIT_CHECK_DATA(!r.masked.empty(), o->dir, ": no image could be masked; ", r.failed[0].image, ": ",
                        r.failed[0].reason);
    nlohmann::json j = CornellMasksReportToJson(r);
    j.update(nlohmann::json{{"output", o->out}, {"method", o->method}});
    PrintReport(o->json, j, FormatCornellMasksReport(r, o->out));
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
  cmd->add_option("--thickness", o->thickness, "Line thickness, pixels (default 2)")->check(IntRange(1, 20));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    CheckImageOutput("-o", o->out);
    cv::Mat image = ReadRgbImage(o->rgb);
    const bool json = std::filesystem::path(o->labels).extension() == ".json";
    RectangleFile labels;
    if (json) labels.grasps = GraspListFromJson(ReadJsonFile(o->labels), o->labels);
    if (!json) labels = ReadCornellRectangles(o->labels);
    DrawStyle style;
    style.thickness_px = o->thickness;
    DrawGrasps(image, labels.grasps, style);
    WriteImageAtomic(o->out, image);
    const size_t n = labels.grasps.size();
    if (o->json) return PrintJson({{"output", o->out}, {"drawn", n}, {"skipped_nan", labels.skipped_nan}});
    std::printf("drew %zu rectangle(s) (%d skipped: NaN) to %s\n", n, labels.skipped_nan, o->out.c_str());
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
  cmd->add_option("--pred", o->pred,
                  "PRED.json: {\"pcd0100\": [{\"x\",\"y\",\"w\",\"h\",\"theta_deg\"}, ...], ...}")
      ->required();
  cmd->add_option("--data", o->data,
                  "Cornell folders with the ground truth, pooled (a name in one of them only)")
      ->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const Predictions pred = PredictionsFromJson(ReadJsonFile(o->pred), o->pred);
    const RectangleMetricAccumulator acc = ScorePredictions(
        pred, ScanCornellFolders(std::vector<std::filesystem::path>(o->data.begin(), o->data.end())),
        o->pred);
    std::string folders;
    for (const std::string& d : o->data) folders += (folders.empty() ? "" : ", ") + d;
    GRASPKIT_CHECK_DATA(acc.images() > 0, folders, ": no image with ground truth to score");
    PrintReport(o->json, ScoreReportJson(acc), FormatScoreReport(acc));
  });
}

}  // namespace graspkit::cli
