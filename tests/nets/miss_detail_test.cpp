// Evaluate's miss detail and top-k (graspkit/nets/evaluate.h) with a stub detector, their keys in
// fold files and eval's JSON (fold_file.h, cross_validate.h), the pooled table and the worst misses
// (miss_table.h), and fold results without the ground truth (fold_file.h).
#include <gtest/gtest.h>

#include <array>
#include <map>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "error_of.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/nets/cross_validate.h"
#include "graspkit/nets/evaluate.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/miss_table.h"
#include "stub_detector.h"
#include "test_util.h"

namespace graspkit::nets {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;
using test::TempDir;

using test::StubDetector;

const Grasp kGt{100, 100, 40, 20, 0.0};

LabeledImage Image(int width, const std::string& group) {
  LabeledImage im;
  im.name = "pcd0" + std::to_string(width);
  im.id = width;
  im.group = group;
  im.bgr = cv::Mat(200, width, CV_8UC3, cv::Scalar(200, 200, 200));
  im.grasps = {kGt};
  return im;
}

// Four images: a hit; the right grasp second behind a miss and a duplicate of it (found at top-3);
// a wrong place; no grasp at all.
struct Fixture {
  std::vector<LabeledImage> images{Image(300, "frames"), Image(301, "crops"), Image(302, "crops"),
                                   Image(303, "crops")};
  StubDetector detector{{{300, {kGt}},
                         {301, {{100, 100, 40, 20, DegToRad(60)}, {101, 100, 40, 20, DegToRad(61)}, kGt}},
                         {302, {{200, 200, 40, 20, 0.0}}},
                         {303, {}}}};
};

TEST(MissDetail, EvaluateRecordsTopOneGroundTruthClassAndTopK) {
  Fixture f;
  const EvaluationResult r = Evaluate(f.detector, f.images);
  ASSERT_EQ(r.per_image.size(), 4u);
  EXPECT_EQ(r.per_image[0].miss, MissClass::kHit);
  EXPECT_EQ(r.per_image[1].miss, MissClass::kAngleBin);
  EXPECT_EQ(r.per_image[2].miss, MissClass::kWrongPlace);
  EXPECT_EQ(r.per_image[3].miss, MissClass::kNoGrasp);
  ASSERT_TRUE(r.per_image[1].top1.has_value());
  EXPECT_NEAR(RadToDeg(r.per_image[1].top1->theta), 60, 1e-9);
  ASSERT_TRUE(r.per_image[1].reference.has_value());
  EXPECT_EQ(r.per_image[1].reference->x, kGt.x);
  EXPECT_FALSE(r.per_image[3].top1.has_value());
  EXPECT_TRUE(r.per_image[3].reference.has_value());
  // The duplicate of the first candidate is skipped: the ground truth is 2nd among distinct ones.
  EXPECT_DOUBLE_EQ(r.per_image[1].top_k_iou[0], 0.0);
  EXPECT_DOUBLE_EQ(r.per_image[1].top_k_iou[1], 1.0);
  EXPECT_DOUBLE_EQ(r.overall.Accuracy(0.25), 0.25);
  EXPECT_DOUBLE_EQ(r.top_k[0].Accuracy(0.25), 0.25);  // top-1 is the metric's
  EXPECT_DOUBLE_EQ(r.top_k[1].Accuracy(0.25), 0.5);
  EXPECT_DOUBLE_EQ(r.top_k[2].Accuracy(0.40), 0.5);
  EXPECT_EQ(r.top_k[1].unpredicted(), 1);
}

// A detector whose DetectAll gives fixed object boxes (keyed by image width) beside the stub's grasps.
class BoxStub : public StubDetector {
 public:
  BoxStub(std::map<int, std::vector<Grasp>> grasps, std::map<int, std::vector<RotatedBox>> boxes)
      : StubDetector(std::move(grasps)), boxes_(std::move(boxes)) {}
  DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) override {
    DetectionOutput out;
    out.grasps = DetectTimed(bgr, timing);
    out.object_boxes = boxes_.at(bgr.cols);
    return out;
  }
  bool HasObjectBoxes() const override { return true; }

 private:
  std::map<int, std::vector<RotatedBox>> boxes_;
};

// The object boxes against the labels' minimum-area rectangles: found and right at IoU > 0.5, the
// best IoU (0 for a labelled box nothing overlaps), the found boxes' angle; label gaps are skipped,
// and labels of another size than the image are not scored.
TEST(MissDetail, ObjectBoxesAreScoredAgainstTheLabelsRectangles) {
  std::vector<LabeledImage> images{Image(300, "frames"), Image(301, "frames"), Image(302, "frames")};
  for (LabeledImage& im : images) im.object_labels = cv::Mat::zeros(im.bgr.size(), CV_32SC1);
  // Image 300: two objects, 80x20 at (100, 100) and 40x40 at (220, 100); label 2 is unused (a gap).
  images[0].object_labels(cv::Rect(60, 90, 80, 20)).setTo(1);
  images[0].object_labels(cv::Rect(200, 80, 40, 40)).setTo(3);
  // Image 301: one object; image 302: one object, but labels of another size (not scored).
  images[1].object_labels(cv::Rect(60, 90, 80, 20)).setTo(1);
  images[2].object_labels = cv::Mat::zeros(10, 10, CV_32SC1);
  const RotatedBox on_first{100, 100, 80, 20, DegToRad(4.0), 0.9}, off{40, 40, 20, 20, 0.0, 0.5};
  BoxStub detector({{300, {kGt}}, {301, {kGt}}, {302, {kGt}}},
                   {{300, {on_first, off}}, {301, {}}, {302, {on_first}}});
  const EvaluationResult r = Evaluate(detector, images);
  const ObjectBoxSummary& b = r.object_boxes;
  EXPECT_EQ(b.images, 2);
  EXPECT_EQ(b.objects, 3);    // two on 300 (the gap skipped), one on 301
  EXPECT_EQ(b.found, 1);      // the first object of 300
  EXPECT_EQ(b.predicted, 2);  // 300's two boxes; 301 has none
  EXPECT_EQ(b.right, 1);
  EXPECT_GT(b.mean_best_iou, 0.7 / 3);
  EXPECT_LT(b.mean_best_iou, 1.0 / 3 + 1e-9);
  EXPECT_NEAR(b.median_angle_error_deg, 4.0, 1.0);
  const nlohmann::json j = ObjectBoxJson(r);
  EXPECT_EQ(j["found"], 1);
  EXPECT_NEAR(j["recall"].get<double>(), 1.0 / 3, 1e-12);
  EXPECT_NEAR(j["precision"].get<double>(), 0.5, 1e-12);
  // A detector without the head scores no boxes.
  StubDetector plain({{300, {kGt}}, {301, {kGt}}, {302, {kGt}}});
  EXPECT_EQ(Evaluate(plain, images).object_boxes.images, 0);
}

TEST(MissDetail, EvalJsonHasTopKAndMissCounts) {
  Fixture f;
  const EvaluationResult r = Evaluate(f.detector, f.images);
  const nlohmann::json j = EvaluationSummaryJson(r, "stub.pt");
  for (const char* k : {"1", "3", "5"}) {
    ASSERT_TRUE(j["top_k"].contains(k)) << k;
    for (const char* t : {"0.25", "0.30", "0.35", "0.40"})
      EXPECT_TRUE(j["top_k"][k].contains(t)) << k << " " << t;
  }
  EXPECT_EQ(j["top_k"]["1"], j["accuracy"]);
  EXPECT_DOUBLE_EQ(j["top_k"]["3"]["0.25"].get<double>(), 0.5);
  EXPECT_EQ(j["misses"]["hit"], 1);
  EXPECT_EQ(j["misses"]["angle_bin"], 1);
  EXPECT_EQ(j["misses"]["wrong_place"], 1);
  EXPECT_EQ(j["misses"]["no_grasp"], 1);
  EXPECT_EQ(j["misses"]["too_big_w"], 0);
  // A fold file's per_image entries carry the detail and read back; old entries still load.
  const nlohmann::json list = PerImageJson(ToScoredImages(r));
  EXPECT_EQ(list[1]["miss"], "angle_bin");
  EXPECT_NEAR(list[1]["top1"]["theta_deg"].get<double>(), 60, 1e-9);
  EXPECT_EQ(list[1]["gt"]["w"], 40.0);
  EXPECT_EQ(list[1]["top_k_iou"]["3"], 1.0);
  EXPECT_FALSE(list[3].contains("top1"));
  const std::vector<ScoredImage> back = ReadPerImage(list, "test");
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(back[2].miss, MissClass::kWrongPlace);
  EXPECT_NEAR(back[1].top1->theta, DegToRad(60), 1e-12);
  EXPECT_EQ(PerImageJson(back), list);
  const std::vector<ScoredImage> old =
      ReadPerImage(nlohmann::json::parse(R"([{"folder": "a", "name": "p", "id": 1,
                                                    "iou": 0.5}])"),
                   "old.json");
  EXPECT_FALSE(old[0].miss.has_value());
  EXPECT_FALSE(old[0].top_k_iou.has_value());
  nlohmann::json bad = list;
  bad[1]["miss"] = "sideways";
  EXPECT_NE(ErrorOf<DataError>([&] { ReadPerImage(bad, "f.json"); }).find("\"sideways\""), std::string::npos);
  bad = list;
  bad[1]["top1"].erase("w");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadPerImage(bad, "f.json"); }).find("\"top1\""), std::string::npos);
  // The CSV: a header, one row per image, empty fields for what an image lacks.
  const std::string csv = MissCsv({{0, back}});
  EXPECT_EQ(csv.rfind("fold,folder,name,id,iou,miss,top1_x,", 0), 0u) << csv;
  EXPECT_NE(csv.find("0,crops,pcd0303,303,0,no_grasp,,,,,,100,"), std::string::npos) << csv;
}

TEST(MissDetail, FoldFilesKeepTopKAndTheTableSplitsByFolder) {
  Fixture f;
  const EvaluationResult r = Evaluate(f.detector, f.images);
  TempDir dir;
  WriteFileAtomic(ProtocolPath(dir.path()), R"({"folds": 3})");
  nlohmann::json result = {{"fold", 0},
                           {"images", 4},
                           {"accuracy", r.overall.AccuracyTable()},
                           {"model_ms_per_image", 1.0},
                           {"ms_per_image", 1.0},
                           {"train_wall_s", 0.0},
                           {"per_image", PerImageJson(ToScoredImages(r))},
                           {"top_k", TopKJson(r)}};
  WriteFoldResult(FoldResultPath(dir.path(), 0), result);
  EXPECT_EQ(ReadFoldResult(FoldResultPath(dir.path(), 0)).at("top_k"), TopKJson(r));
  WriteFoldResult(FoldResultPath(dir.path(), 2), result);  // fold 1 unfinished
  const MissTable t = PoolMissClasses({dir.path()});
  EXPECT_EQ(t.images, 8);
  EXPECT_EQ(t.fold_files.size(), 2u);
  EXPECT_EQ(t.all.at(MissClass::kHit), 2);
  EXPECT_EQ(t.all.at(MissClass::kOther), 0);
  EXPECT_EQ(t.folder_images.at("frames"), 2);
  EXPECT_EQ(t.folder_images.at("crops"), 6);
  EXPECT_EQ(t.per_folder.at("frames").at(MissClass::kHit), 2);
  EXPECT_EQ(t.per_folder.at("crops").at(MissClass::kNoGrasp), 2);
  EXPECT_EQ(t.per_folder.at("crops").at(MissClass::kHit), 0);
  // A fold scored before miss classes were kept is refused, saying how to mend it.
  result["per_image"] = nlohmann::json::parse(R"([{"folder": "a", "name": "pcd0100", "id": 1, "iou": 0.5}])");
  WriteFoldResult(FoldResultPath(dir.path(), 2), result);
  const std::string e = ErrorOf<DataError>([&] { PoolMissClasses({dir.path()}); });
  EXPECT_NE(e.find("fold2.json"), std::string::npos) << e;
  EXPECT_NE(e.find("--rescore"), std::string::npos) << e;
  // A malformed top_k is named.
  result["top_k"] = {{"1", 0.5}};
  WriteFoldResult(FoldResultPath(dir.path(), 2), result);
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldResult(FoldResultPath(dir.path(), 2)); }).find("\"top_k\""),
            std::string::npos);
}

// A scored image for WorstMisses: its miss class, IoU and top-5 IoU (nullopt: no top_k_iou).
ScoredImage Scored(const std::string& name, MissClass miss, double iou, std::optional<double> top5,
                   bool ground_truth = true) {
  ScoredImage s;
  s.folder = "crops";
  s.name = name;
  s.iou = iou;
  s.miss = miss;
  if (top5) s.top_k_iou = std::array<double, kReportedTopK.size()>{iou, *top5, *top5};
  if (ground_truth) s.ground_truth = kGt;
  return s;
}

std::vector<std::string> Names(const std::vector<RankedMiss>& misses) {
  std::vector<std::string> names;
  for (const RankedMiss& m : misses) names.push_back(m.image->name + "/" + std::to_string(m.fold));
  return names;
}

TEST(WorstMisses, NotFoundInTopFiveFirstThenAscendingIoUStable) {
  const std::vector<std::pair<int, std::vector<ScoredImage>>> folds = {
      {0,
       {Scored("found_low", MissClass::kAngleBin, 0.05, 0.6), Scored("hit", MissClass::kHit, 0.9, 0.9),
        Scored("lost_mid", MissClass::kWrongPlace, 0.2, 0.1),
        Scored("no_gt", MissClass::kNoGrasp, 0, 0, false),
        Scored("lost_zero_a", MissClass::kNoGrasp, 0.0, 0.0)}},
      {1,
       {Scored("found_high", MissClass::kTooBigW, 0.2, 0.3),
        Scored("lost_zero_b", MissClass::kOther, 0.0, std::nullopt),
        // Top-5 IoU 0.25 exactly is not correct at J > 0.25: not found.
        Scored("lost_edge", MissClass::kWrongPlace, 0.1, 0.25),
        Scored("found_tie", MissClass::kAngleBin, 0.05, 0.9)}}};
  EXPECT_EQ(Names(WorstMisses(folds, 100, "--misses")),
            (std::vector<std::string>{"lost_zero_a/0", "lost_zero_b/1", "lost_edge/1", "lost_mid/0",
                                      "found_low/0", "found_tie/1", "found_high/1"}));
  EXPECT_EQ(Names(WorstMisses(folds, 3, "--misses")),
            (std::vector<std::string>{"lost_zero_a/0", "lost_zero_b/1", "lost_edge/1"}));
  EXPECT_TRUE(WorstMisses(folds, 0, "--misses").empty());
  EXPECT_EQ(WorstMisses(folds, 1, "--misses").front().image, &folds[0].second[4]);  // points into `folds`
  EXPECT_TRUE(WorstMisses({{-1, {Scored("hit", MissClass::kHit, 0.9, 0.9)}}}, 5, "--misses").empty());
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { WorstMisses(folds, -1, "--misses"); }).find("got -1"),
            std::string::npos);
}

TEST(WorstMisses, AnImageWithoutAMissClassIsADataError) {
  ScoredImage unclassified = Scored("pcd0102", MissClass::kHit, 0.5, 0.5);
  unclassified.miss.reset();  // scored before miss classes were kept
  const std::vector<std::pair<int, std::vector<ScoredImage>>> folds = {
      {2, {Scored("pcd0101", MissClass::kHit, 0.9, 0.9), unclassified}}};
  EXPECT_EQ(
      ErrorOf<DataError>([&] { WorstMisses(folds, 5, "--misses"); }),
      "--misses: image pcd0102 of fold 2 has no miss class (its fold file was scored before they were kept): "
      "add --rescore");
}

TEST(FoldFile, WithoutGroundTruthDropsOnlyGt) {
  Fixture f;
  const EvaluationResult r = Evaluate(f.detector, f.images);
  const nlohmann::json result = {{"fold", 0},
                                 {"images", 4},
                                 {"accuracy", r.overall.AccuracyTable()},
                                 {"model_ms_per_image", 1.0},
                                 {"ms_per_image", 1.0},
                                 {"train_wall_s", 0.0},
                                 {"per_image", PerImageJson(ToScoredImages(r))},
                                 {"top_k", TopKJson(r)}};
  ASSERT_TRUE(result["per_image"][1].contains("gt"));
  const nlohmann::json stripped = WithoutGroundTruth(result);
  // The same document but for each entry's "gt".
  nlohmann::json expected = result;
  for (nlohmann::json& e : expected["per_image"]) e.erase("gt");
  EXPECT_EQ(stripped, expected);
  EXPECT_EQ(stripped.dump().find("\"gt\""), std::string::npos);
  const std::vector<ScoredImage> back = ReadPerImage(stripped.at("per_image"), "stripped");
  for (const ScoredImage& s : back) EXPECT_FALSE(s.ground_truth.has_value()) << s.name;
  EXPECT_EQ(back[1].miss, MissClass::kAngleBin);
  EXPECT_TRUE(back[1].top1.has_value());
  // Without per_image, or with what ReadPerImage would refuse, it changes nothing.
  nlohmann::json old = result;
  old.erase("per_image");
  EXPECT_EQ(WithoutGroundTruth(old), old);
  const nlohmann::json odd = {{"per_image", {1, "x"}}};
  EXPECT_EQ(WithoutGroundTruth(odd), odd);
}

}  // namespace
}  // namespace graspkit::nets
