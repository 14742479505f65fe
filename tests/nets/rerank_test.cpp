// The learned re-ranking of a detection's top candidates (graspkit/nets/rerank.h): its features,
// the listwise fit on synthetic examples, Apply's contract, the reranker file, the chooser and the
// collection of examples with a stub detector.
#include "graspkit/nets/rerank.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "error_of.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/rectangle_metric.h"
#include "stub_detector.h"
#include "test_util.h"

namespace graspkit::nets {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;
using test::TempDir;

using test::StubDetector;

size_t FeatureIndex(const std::string& name) {
  const std::vector<std::string>& names = RerankFeatureNames();
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return static_cast<size_t>(it - names.begin());
}

double FeatureOf(const std::vector<double>& row, const std::string& name) {
  return row.at(FeatureIndex(name));
}

// A reranker that scores candidates by one feature alone (no standardisation).
Reranker ByFeature(const std::string& name, double weight, int candidates) {
  Reranker r;
  r.candidates = candidates;
  const size_t n = RerankFeatureNames().size();
  r.mean.assign(n, 0.0);
  r.scale.assign(n, 1.0);
  r.weights.assign(n, 0.0);
  r.weights[FeatureIndex(name)] = weight;
  return r;
}

// Five distinct grasps along a row, scores 0.9 down to 0.5.
DetectionOutput FiveGrasps() {
  DetectionOutput d;
  for (int i = 0; i < 5; ++i)
    d.grasps.push_back({30.0 + 60 * i, 50, 40, 20, DegToRad(10 * i), 0.9 - 0.1 * i});
  return d;
}

// A 160×120 object probability with the object (1) on the 30×30 square centred at (cx, cy).
cv::Mat MaskWithBlob(int cx, int cy) {
  cv::Mat p(120, 160, CV_32FC1, cv::Scalar(0));
  p(cv::Rect(cx - 15, cy - 15, 30, 30)).setTo(1.0f);
  return p;
}

void ExpectAllFinite(const std::vector<std::vector<double>>& rows) {
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), RerankFeatureNames().size()) << "row " << i;
    for (size_t k = 0; k < rows[i].size(); ++k) {
      EXPECT_TRUE(std::isfinite(rows[i][k])) << "row " << i << " " << RerankFeatureNames()[k];
    }
  }
}

// One synthetic training image: three candidates, the one on the object (the mask's blob) correct.
// In two images of three it is ranked second behind one off the object; in the third, first.
RerankExample SyntheticExample(std::mt19937& rng, DetectionOutput* detection_out = nullptr) {
  std::uniform_int_distribution<int> blob_x(25, 55), y(25, 95), off_x(105, 140);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05), angle(-1.0, 1.0);
  const bool correct_first = std::uniform_int_distribution<int>(0, 2)(rng) == 0;
  const int bx = blob_x(rng), by = y(rng);
  DetectionOutput d;
  d.object_probability = MaskWithBlob(bx, by);
  const Grasp on{static_cast<double>(bx), static_cast<double>(by), 40, 20, angle(rng), 0};
  const Grasp off1{static_cast<double>(off_x(rng)), static_cast<double>(y(rng)), 40, 20, angle(rng), 0};
  const Grasp off2{static_cast<double>(off_x(rng)), static_cast<double>(y(rng)), 36, 18, angle(rng), 0};
  d.grasps = correct_first ? std::vector<Grasp>{on, off1, off2} : std::vector<Grasp>{off1, on, off2};
  const double scores[] = {0.9, 0.8, 0.6};
  for (int i = 0; i < 3; ++i) d.grasps[i].score = scores[i] + jitter(rng);
  RerankExample e;
  e.features = RerankFeatures(d, 10);
  e.correct = correct_first ? std::vector<bool>{true, false, false} : std::vector<bool>{false, true, false};
  if (detection_out) *detection_out = d;
  return e;
}

std::vector<RerankExample> SyntheticExamples(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<RerankExample> out;
  for (int i = 0; i < n; ++i) out.push_back(SyntheticExample(rng));
  return out;
}

RerankFitParams SmallFit() {
  RerankFitParams p;
  p.candidates = 3;
  p.iterations = 500;
  return p;
}

// --- RerankFeatures ---

TEST(RerankFeatures, OneRowPerCandidateUpToTheGraspCount) {
  const DetectionOutput d = FiveGrasps();
  EXPECT_EQ(RerankFeatures(d, 3).size(), 3u);
  EXPECT_EQ(RerankFeatures(d, 5).size(), 5u);
  EXPECT_EQ(RerankFeatures(d, 10).size(), 5u);
  EXPECT_EQ(RerankFeatures(d, 1).size(), 1u);
  EXPECT_TRUE(RerankFeatures(DetectionOutput{}, 10).empty());
  ExpectAllFinite(RerankFeatures(d, 10));
  EXPECT_EQ(RerankFeatureNames().size(), RerankFeatures(d, 10)[0].size());
}

TEST(RerankFeatures, RejectsZeroCandidates) {
  const std::string e = ErrorOf<std::invalid_argument>([] { RerankFeatures(FiveGrasps(), 0); });
  EXPECT_NE(e.find("candidates"), std::string::npos) << e;
}

TEST(RerankFeatures, DegenerateGraspsGiveFiniteFeatures) {
  DetectionOutput d;
  d.grasps = {{50, 50, 0, 0, 0.0, 0.0}, {50, 50, 0, 20, DegToRad(-90), 0.0}, {-5, 500, 0, 0, 0.3, 0.0}};
  ExpectAllFinite(RerankFeatures(d, 10));
  d.object_probability = MaskWithBlob(50, 50);
  ExpectAllFinite(RerankFeatures(d, 10));
  d.object_boxes = {{50, 50, 60, 30, 0.2, 0.9}, {0, 0, 0, 0, 0.0, 0.1}};
  ExpectAllFinite(RerankFeatures(d, 10));
  d.object_probability = cv::Mat();
  ExpectAllFinite(RerankFeatures(d, 10));
}

TEST(RerankFeatures, WithoutMaskOrBoxesThoseFeaturesAreZero) {
  const std::vector<std::vector<double>> rows = RerankFeatures(FiveGrasps(), 10);
  for (const auto& row : rows) {
    for (const char* name : {"has_mask", "p_centre", "p_opening", "p_tips", "p_box", "extent", "has_box",
                             "in_box", "box_angle_cos", "log_w_box"}) {
      EXPECT_EQ(FeatureOf(row, name), 0.0) << name;
    }
  }
  // A mask of another type than CV_32FC1 is not read.
  DetectionOutput d = FiveGrasps();
  d.object_probability = cv::Mat(120, 400, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(FeatureOf(RerankFeatures(d, 10)[0], "has_mask"), 0.0);
  EXPECT_EQ(FeatureOf(RerankFeatures(d, 10)[0], "p_centre"), 0.0);
}

TEST(RerankFeatures, MaskGivesTheObjectProbabilityAtTheCentre) {
  DetectionOutput d;
  d.object_probability = MaskWithBlob(40, 60);
  d.grasps = {{40, 60, 40, 20, 0.0, 0.9}, {130, 60, 40, 20, 0.0, 0.8}};
  const std::vector<std::vector<double>> rows = RerankFeatures(d, 10);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(FeatureOf(rows[0], "has_mask"), 1.0);
  EXPECT_EQ(FeatureOf(rows[1], "has_mask"), 1.0);
  EXPECT_NEAR(FeatureOf(rows[0], "p_centre"), 1.0, 1e-9);
  EXPECT_NEAR(FeatureOf(rows[1], "p_centre"), 0.0, 1e-9);
  // The blob is 30 px wide, the opening 40 px: the tips at ±0.5 w lie off it, the centre line on it.
  EXPECT_GT(FeatureOf(rows[0], "p_opening"), 0.5);
  EXPECT_LT(FeatureOf(rows[0], "p_tips"), 0.1);
  EXPECT_GT(FeatureOf(rows[0], "extent"), 0.5);
  EXPECT_EQ(FeatureOf(rows[1], "extent"), 0.0);
}

TEST(RerankFeatures, BoxFeaturesSayWhetherTheCentreIsInABox) {
  DetectionOutput d = FiveGrasps();               // centres at x = 30, 90, 150, 210, 270
  d.object_boxes = {{30, 50, 20, 60, 0.0, 0.9}};  // short side along x: closes along θ = 0
  const std::vector<std::vector<double>> rows = RerankFeatures(d, 10);
  EXPECT_EQ(FeatureOf(rows[0], "has_box"), 1.0);
  EXPECT_EQ(FeatureOf(rows[0], "in_box"), 1.0);
  EXPECT_NEAR(FeatureOf(rows[0], "box_angle_cos"), 1.0, 1e-9);  // the first grasp has θ = 0
  EXPECT_NEAR(FeatureOf(rows[0], "log_w_box"), std::log(40.0 / 20.0), 1e-9);
  EXPECT_EQ(FeatureOf(rows[1], "has_box"), 1.0);
  EXPECT_EQ(FeatureOf(rows[1], "in_box"), 0.0);
  EXPECT_EQ(FeatureOf(rows[1], "box_angle_cos"), 0.0);
}

TEST(RerankFeatures, RankAndScoreRatioFollowTheDetectorsOrder) {
  const std::vector<std::vector<double>> rows = RerankFeatures(FiveGrasps(), 5);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR(FeatureOf(rows[i], "rank"), i / 4.0, 1e-12);
    EXPECT_NEAR(FeatureOf(rows[i], "score"), 0.9 - 0.1 * i, 1e-12);
    EXPECT_NEAR(FeatureOf(rows[i], "score_ratio"), (0.9 - 0.1 * i) / 0.9, 1e-12);
  }
}

// --- FitReranker ---

TEST(RerankFit, LearnsToPutTheCandidateOnTheObjectFirst) {
  const std::vector<RerankExample> train = SyntheticExamples(60, 7);
  const Reranker r = FitReranker(train, SmallFit());
  EXPECT_EQ(r.candidates, 3);
  EXPECT_EQ(r.fit["images"], 60);
  EXPECT_GT(r.fit["top1_after"].get<double>(), r.fit["top1_before"].get<double>());
  EXPECT_LT(r.fit["top1_before"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(r.fit["top1_after"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(r.fit["any_correct"].get<double>(), 1.0);
  // Held-out images where the right grasp is second: Apply puts it first, with the top score.
  std::mt19937 rng(99);
  int checked = 0;
  for (int i = 0; i < 30; ++i) {
    DetectionOutput d;
    const RerankExample e = SyntheticExample(rng, &d);
    if (!e.correct[1]) continue;
    const DetectionOutput ranked = r.Apply(d);
    ASSERT_EQ(ranked.grasps.size(), 3u);
    EXPECT_EQ(ranked.grasps[0].x, d.grasps[1].x) << "image " << i;
    EXPECT_EQ(ranked.grasps[0].y, d.grasps[1].y) << "image " << i;
    EXPECT_EQ(ranked.grasps[0].score, d.grasps[0].score) << "image " << i;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(RerankFit, IsDeterministic) {
  const std::vector<RerankExample> train = SyntheticExamples(40, 3);
  const Reranker a = FitReranker(train, SmallFit());
  const Reranker b = FitReranker(train, SmallFit());
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.scale, b.scale);
  EXPECT_EQ(a.fit, b.fit);
}

TEST(RerankFit, NoInformativeExampleIsADataError) {
  std::vector<RerankExample> none = SyntheticExamples(5, 1);
  for (auto& e : none) e.correct.assign(e.correct.size(), false);
  EXPECT_NE(ErrorOf<DataError>([&] { FitReranker(none, SmallFit()); }).find("nothing to learn"),
            std::string::npos);
  for (auto& e : none) e.correct.assign(e.correct.size(), true);
  EXPECT_NE(ErrorOf<DataError>([&] { FitReranker(none, SmallFit()); }).find("nothing to learn"),
            std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { FitReranker({}, SmallFit()); }).find("no candidates"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { FitReranker({RerankExample{}}, SmallFit()); }).find("no candidates"),
            std::string::npos);
}

TEST(RerankFit, RejectsRowsOfAnotherWidth) {
  std::vector<RerankExample> train = SyntheticExamples(3, 1);
  train[1].features[0].pop_back();
  const std::string e = ErrorOf<std::invalid_argument>([&] { FitReranker(train, SmallFit()); });
  EXPECT_NE(e.find("features"), std::string::npos) << e;
}

TEST(RerankFitParams, ValidateNamesTheBadField) {
  const auto error_of = [](RerankFitParams p) {
    return ErrorOf<std::invalid_argument>([&] { p.Validate(); });
  };
  EXPECT_NO_THROW(RerankFitParams{}.Validate());
  RerankFitParams p;
  p.candidates = 1;
  EXPECT_NE(error_of(p).find("candidates"), std::string::npos);
  p.candidates = 101;
  EXPECT_NE(error_of(p).find("candidates"), std::string::npos);
  p.candidates = 100;
  EXPECT_NO_THROW(p.Validate());
  p = {};
  p.jaccard = 0;
  EXPECT_NE(error_of(p).find("jaccard"), std::string::npos);
  p.jaccard = 1;
  EXPECT_NE(error_of(p).find("jaccard"), std::string::npos);
  p = {};
  p.l2 = -1e-3;
  EXPECT_NE(error_of(p).find("l2"), std::string::npos);
  p = {};
  p.iterations = 0;
  EXPECT_NE(error_of(p).find("iterations"), std::string::npos);
  p = {};
  p.learning_rate = 0;
  EXPECT_NE(error_of(p).find("learning_rate"), std::string::npos);
  // The fit checks them too.
  p = {};
  p.candidates = 1;
  EXPECT_THROW(FitReranker(SyntheticExamples(3, 1), p), std::invalid_argument);
}

// --- Reranker::Apply ---

TEST(RerankApply, ReordersTheCandidatesAndKeepsTheScores) {
  const DetectionOutput d = FiveGrasps();
  const DetectionOutput r = ByFeature("rank", 1.0, 3).Apply(d);  // the last of the first three wins
  ASSERT_EQ(r.grasps.size(), 5u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.grasps[k].x, d.grasps[2 - k].x) << k;
    EXPECT_EQ(r.grasps[k].theta, d.grasps[2 - k].theta) << k;
    EXPECT_EQ(r.grasps[k].score, d.grasps[k].score) << k;  // the k-th highest score
  }
  for (int k = 3; k < 5; ++k) {
    EXPECT_EQ(r.grasps[k].x, d.grasps[k].x) << k;
    EXPECT_EQ(r.grasps[k].score, d.grasps[k].score) << k;
  }
}

TEST(RerankApply, ScoresStayTheSameMultiset) {
  DetectionOutput d = FiveGrasps();
  d.grasps[1].score = 0.3;  // not sorted by score: Apply still hands out the sorted scores
  const DetectionOutput r = ByFeature("rank", 1.0, 5).Apply(d);
  std::vector<double> before, after;
  for (const Grasp& g : d.grasps) before.push_back(g.score);
  for (const Grasp& g : r.grasps) after.push_back(g.score);
  std::vector<double> sorted = before;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  EXPECT_EQ(after, sorted);
}

TEST(RerankApply, KeepsTheStageTwoOutputs) {
  DetectionOutput d = FiveGrasps();
  d.object_probability = cv::Mat(120, 400, CV_32FC1, cv::Scalar(0.25));
  d.object_boxes = {{30, 50, 20, 60, 0.0, 0.9}, {200, 50, 20, 60, 0.5, 0.4}};
  const DetectionOutput r = ByFeature("rank", 1.0, 3).Apply(d);
  EXPECT_EQ(r.object_probability.data, d.object_probability.data);
  ASSERT_EQ(r.object_boxes.size(), 2u);
  EXPECT_EQ(r.object_boxes[1].x, 200);
  EXPECT_EQ(r.object_boxes[1].theta, 0.5);
}

TEST(RerankApply, ZeroOrOneGraspComesBackUnchanged) {
  const Reranker rr = ByFeature("rank", 1.0, 3);
  EXPECT_TRUE(rr.Apply(DetectionOutput{}).grasps.empty());
  DetectionOutput one;
  one.grasps = {{10, 20, 30, 15, 0.4, 0.7}};
  const DetectionOutput r = rr.Apply(one);
  ASSERT_EQ(r.grasps.size(), 1u);
  EXPECT_EQ(r.grasps[0].x, 10);
  EXPECT_EQ(r.grasps[0].theta, 0.4);
  EXPECT_EQ(r.grasps[0].score, 0.7);
}

// --- The reranker file ---

TEST(RerankFile, JsonAndFileRoundTrip) {
  const Reranker r = FitReranker(SyntheticExamples(20, 5), SmallFit());
  const Reranker back = Reranker::FromJson(r.ToJson(), "mem");
  EXPECT_EQ(back.candidates, r.candidates);
  EXPECT_EQ(back.mean, r.mean);
  EXPECT_EQ(back.scale, r.scale);
  EXPECT_EQ(back.weights, r.weights);
  EXPECT_EQ(back.fit, r.fit);
  EXPECT_EQ(r.ToJson()["format"], "graspkit-reranker");
  EXPECT_EQ(r.ToJson()["features"], nlohmann::json(RerankFeatureNames()));
  TempDir dir;
  const fs::path file = dir.path() / "reranker.json";
  WriteReranker(file, r);
  const Reranker read = ReadReranker(file);
  EXPECT_EQ(read.weights, r.weights);
  EXPECT_EQ(read.scale, r.scale);
  EXPECT_EQ(read.ToJson(), r.ToJson());
}

// The DataError that ReadReranker gives for `text` written to `file`; checked to be one line naming
// the file.
std::string ReadError(const fs::path& file, const std::string& text) {
  WriteFileAtomic(file, text);
  const std::string e = ErrorOf<DataError>([&] { ReadReranker(file); });
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  return e;
}

TEST(RerankFile, ReadErrorsAreOneLineAndNameTheFile) {
  TempDir dir;
  const fs::path file = dir.path() / "r.json";
  const nlohmann::json good = ByFeature("rank", 1.0, 3).ToJson();
  {
    const fs::path missing = dir.path() / "missing.json";
    const std::string e = ErrorOf<DataError>([&] { ReadReranker(missing); });
    EXPECT_NE(e.find(missing.string()), std::string::npos) << e;
  }
  ReadError(file, "{ \"format\": ");
  nlohmann::json j = good;
  j["format"] = "graspkit-model";
  EXPECT_NE(ReadError(file, j.dump()).find("graspkit-reranker"), std::string::npos);
  j = good;
  j["format"] = 7;
  EXPECT_NE(ReadError(file, j.dump()).find("graspkit-reranker"), std::string::npos);
  j = good;
  j["version"] = 2;
  EXPECT_NE(ReadError(file, j.dump()).find("version"), std::string::npos);
  j = good;
  j["features"][0] = "scorez";
  EXPECT_NE(ReadError(file, j.dump()).find("feature list"), std::string::npos);
  j = good;
  j["features"].erase(j["features"].size() - 1);
  EXPECT_NE(ReadError(file, j.dump()).find("feature list"), std::string::npos);
  j = good;
  j["weights"].erase(j["weights"].size() - 1);
  EXPECT_NE(ReadError(file, j.dump()).find("weights must be an array of"), std::string::npos);
  j = good;
  j.erase("mean");
  EXPECT_NE(ReadError(file, j.dump()).find("mean"), std::string::npos);
  j = good;
  j["scale"][3] = 0.0;
  EXPECT_NE(ReadError(file, j.dump()).find("scale[3]"), std::string::npos);
  j = good;
  j["scale"][2] = -1.0;
  EXPECT_NE(ReadError(file, j.dump()).find("scale[2]"), std::string::npos);
  j = good;
  j["weights"][1] = "big";
  EXPECT_NE(ReadError(file, j.dump()).find("weights[1]"), std::string::npos);
  j = good;
  j["candidates"] = 1;
  EXPECT_NE(ReadError(file, j.dump()).find("candidates"), std::string::npos);
  j = good;
  j.erase("candidates");
  EXPECT_NE(ReadError(file, j.dump()).find("candidates"), std::string::npos);
  ReadError(file, "[1, 2]");
}

TEST(RerankFile, NonFiniteNumbersAreRefused) {
  const nlohmann::json good = ByFeature("rank", 1.0, 3).ToJson();
  nlohmann::json j = good;
  j["weights"][4] = std::nan("");
  std::string e = ErrorOf<DataError>([&] { Reranker::FromJson(j, "r.json"); });
  EXPECT_NE(e.find("r.json"), std::string::npos) << e;
  EXPECT_NE(e.find("weights[4]"), std::string::npos) << e;
  j = good;
  j["scale"][0] = std::numeric_limits<double>::infinity();
  e = ErrorOf<DataError>([&] { Reranker::FromJson(j, "r.json"); });
  EXPECT_NE(e.find("scale[0]"), std::string::npos) << e;
  // A file cannot spell NaN: it is written as null, which is not a number.
  TempDir dir;
  j = good;
  j["mean"][0] = std::nan("");
  EXPECT_NE(ReadError(dir.path() / "nan.json", j.dump()).find("mean[0]"), std::string::npos);
}

// --- WithReranker ---

TEST(RerankChooser, WithoutAChooserGivesTheRerankedTopOne) {
  const DetectionOutput d = FiveGrasps();
  const GraspChooser choose = WithReranker(ByFeature("rank", 1.0, 3), {});
  const std::optional<Grasp> g = choose(d, cv::Mat());
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->x, d.grasps[2].x);
  EXPECT_EQ(g->score, d.grasps[0].score);
  EXPECT_FALSE(choose(DetectionOutput{}, cv::Mat()).has_value());
}

TEST(RerankChooser, AChooserSeesTheRerankedDetection) {
  const DetectionOutput d = FiveGrasps();
  const cv::Mat bgr(10, 20, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<double> seen_x;
  const uchar* seen_image = nullptr;
  const GraspChooser second = [&](const DetectionOutput& ranked,
                                  const cv::Mat& image) -> std::optional<Grasp> {
    for (const Grasp& g : ranked.grasps) seen_x.push_back(g.x);
    seen_image = image.data;
    return ranked.grasps[1];
  };
  const std::optional<Grasp> g = WithReranker(ByFeature("rank", 1.0, 3), second)(d, bgr);
  EXPECT_EQ(seen_x,
            (std::vector<double>{d.grasps[2].x, d.grasps[1].x, d.grasps[0].x, d.grasps[3].x, d.grasps[4].x}));
  EXPECT_EQ(seen_image, bgr.data);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->x, d.grasps[1].x);
}

// --- CollectRerankExamples ---

const Grasp kGt{100, 100, 40, 20, 0.0};

LabeledImage Image(int width, std::vector<Grasp> grasps) {
  LabeledImage im;
  im.name = "pcd0" + std::to_string(width);
  im.id = width;
  im.bgr = cv::Mat(200, width, CV_8UC3, cv::Scalar(200, 200, 200));
  im.grasps = std::move(grasps);
  return im;
}

TEST(RerankCollect, SkipsImagesWithoutGroundTruthAndFlagsCorrectCandidates) {
  // IoU with kGt of a copy moved dx along x: (40 − dx) / (40 + dx); 1/3 at 20, 1/4 at 24.
  const std::vector<Grasp> ranked = {{100, 100, 40, 20, DegToRad(60), 0.9},  // at the place, 60° off
                                     {124, 100, 40, 20, 0.0, 0.8},           // IoU 0.25
                                     {120, 100, 40, 20, 0.0, 0.7},           // IoU 0.33
                                     {100, 100, 40, 20, 0.0, 0.6},           // the ground truth
                                     {300, 100, 40, 20, 0.0, 0.5}};          // beyond `candidates`
  StubDetector detector({{300, ranked}, {301, ranked}, {302, {}}});
  const std::vector<LabeledImage> images = {Image(300, {kGt}), Image(301, {}), Image(302, {kGt})};
  RerankFitParams params;
  params.candidates = 4;
  params.jaccard = 0.3;
  std::vector<std::pair<int, int>> progress;
  const std::vector<RerankExample> examples = CollectRerankExamples(
      detector, images, params, [&](int done, int total) { progress.emplace_back(done, total); });
  EXPECT_EQ(detector.calls, 2);  // the image without ground truth is not run
  ASSERT_EQ(examples.size(), 2u);
  ASSERT_EQ(examples[0].features.size(), 4u);
  EXPECT_EQ(examples[0].correct, (std::vector<bool>{false, false, true, true}));
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(examples[0].correct[k], IsCorrectAt(BestMatchingIoU(ranked[k], {kGt}), params.jaccard)) << k;
    EXPECT_EQ(examples[0].features[k], RerankFeatures(DetectionOutput{ranked, {}, {}}, 4)[k]) << k;
  }
  // An image with ground truth where the detector finds nothing gives an example without rows.
  EXPECT_TRUE(examples[1].features.empty());
  EXPECT_TRUE(examples[1].correct.empty());
  EXPECT_EQ(progress, (std::vector<std::pair<int, int>>{{1, 3}, {2, 3}, {3, 3}}));
  // At a lower threshold the 0.25 candidate is correct too.
  params.jaccard = 0.2;
  EXPECT_EQ(CollectRerankExamples(detector, images, params)[0].correct,
            (std::vector<bool>{false, true, true, true}));
}

TEST(RerankCollect, RejectsBadParams) {
  StubDetector detector({});
  RerankFitParams params;
  params.jaccard = 1.0;
  EXPECT_THROW(CollectRerankExamples(detector, {}, params), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::nets
