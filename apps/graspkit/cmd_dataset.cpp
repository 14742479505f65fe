// graspkit dataset stats / to-pred, graspkit draw, graspkit score.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/data/cornell.h"
#include "graspkit/data/dataset_stats.h"
#include "graspkit/vision/draw.h"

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

}  // namespace

void RegisterDataset(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "Inspect Cornell grasping data");
  dataset->require_subcommand(1);
  RegisterStats(*dataset);
  RegisterToPred(*dataset);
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
