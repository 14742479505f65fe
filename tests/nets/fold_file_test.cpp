// The k-fold work folder's files (graspkit/nets/fold_file.h) and the default-model search
// (graspkit/nets/model_lookup.h): round trips, malformed input, protocol refusal, lookup order.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/nets/cross_validate.h"
#include "graspkit/nets/fold_file.h"
#include "graspkit/nets/model_lookup.h"
#include "test_util.h"
#include "error_of.h"

namespace graspkit::nets {
namespace {

using test::ErrorOf;

namespace fs = std::filesystem;
using test::TempDir;

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(FoldFile, PerImageRoundTripKeepsEveryField) {
  const std::vector<ScoredImage> scores = {{"01", "pcd0100", 100, 0.3125}, {"crops, b", "pcd0101r", 101, 0.0}};
  const std::vector<ScoredImage> back = ReadPerImage(PerImageJson(scores), "test");
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].folder, scores[i].folder);
    EXPECT_EQ(back[i].name, scores[i].name);
    EXPECT_EQ(back[i].id, scores[i].id);
    EXPECT_EQ(back[i].iou, scores[i].iou);  // exact
  }
}

TEST(FoldFile, MalformedPerImageIsRefusedNamingTheFile) {
  EXPECT_NE(ErrorOf<DataError>([] { ReadPerImage(nlohmann::json::object(), "f.json"); }).find("f.json: per_image is not a list"),
            std::string::npos);
  const nlohmann::json no_iou = nlohmann::json::parse(R"([{"folder": "01", "name": "pcd0100", "id": 100}])");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadPerImage(no_iou, "f.json"); }).find("f.json: malformed per_image entry"),
            std::string::npos);
  const nlohmann::json float_id =
      nlohmann::json::parse(R"([{"folder": "01", "name": "pcd0100", "id": 1.5, "iou": 0.5}])");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadPerImage(float_id, "f.json"); }).find("malformed"), std::string::npos);
}

TEST(FoldFile, PerImageCsvQuotesAndMarksEachThreshold) {
  const std::string csv = PerImageCsv({{-1, {{"a,b", "pcd0100", 100, 0.32}}}, {2, {{"01", "x\"y", 7, 0.25}}}});
  EXPECT_EQ(csv,
            "fold,folder,name,id,iou,correct_0.25,correct_0.30,correct_0.35,correct_0.40\n"
            "-1,\"a,b\",pcd0100,100,0.32000000000000001,1,1,0,0\n"
            "2,01,\"x\"\"y\",7,0.25,0,0,0,0\n");  // IoU = J is not above J
}

TEST(FoldFile, FoldResultWriteReadRoundTrip) {
  TempDir dir;
  const nlohmann::json result = {{"fold", 1},
                                 {"images", 3},
                                 {"accuracy", {{"0.25", 2.0 / 3}, {"0.30", 1.0 / 3}}},
                                 {"model_ms_per_image", 12.5},
                                 {"ms_per_image", 14.0},
                                 {"train_wall_s", 100.0},
                                 {"per_folder", {{"01", {{"images", 3}}}}},
                                 {"per_image", PerImageJson({{"01", "pcd0100", 100, 0.5}})}};
  const fs::path file = FoldResultPath(dir.path(), 1);
  EXPECT_EQ(file.filename(), "fold1.json");
  EXPECT_EQ(FoldCheckpointPath(dir.path(), 1).filename(), "fold1.pt");
  WriteFoldResult(file, result);
  EXPECT_EQ(ReadFoldResult(file), result);
  EXPECT_EQ(ReadFileToString(file), result.dump(2) + "\n");
  const std::vector<ScoredImage> scores = ReadFoldScores(file);
  ASSERT_EQ(scores.size(), 1u);
  EXPECT_EQ(scores[0].name, "pcd0100");
}

TEST(FoldFile, MalformedFoldResultsAreRefused) {
  TempDir dir;
  const fs::path file = dir.path() / "fold0.json";
  WriteText(file, R"({"images": 3, "accuracy": {"0.25": 0.5}})");  // no times
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldResult(file); }).find("fold0.json: not a fold result"), std::string::npos);
  WriteText(file, R"({"images": 3, "accuracy": {"0.25": "high"}, "model_ms_per_image": 1, "ms_per_image": 1,
                      "train_wall_s": 1})");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldResult(file); }).find("key \"accuracy\" must be an object of numbers"),
            std::string::npos);
  WriteText(file, "{\"images\": [");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldResult(file); }).find("fold0.json"), std::string::npos);
  WriteText(file, R"({"fold": 0, "images": 3})");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldScores(file); }).find("has no per-image scores"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldResult(dir.path() / "fold9.json"); }).find("fold9.json"), std::string::npos);
}

// Strict reading: a key of the wrong type names the file and the key, an unknown key is an error,
// and a fold file that is there but is not a file is not taken for an unfinished fold.
TEST(FoldFile, FoldResultsAreReadStrictly) {
  TempDir dir;
  const fs::path file = dir.path() / "fold0.json";
  const std::string per_image = PerImageJson({{"01", "pcd0100", 100, 0.5}}).dump();
  WriteText(file, R"({"fold": 0, "images": "many", "per_image": )" + per_image + "}");
  EXPECT_EQ(ErrorOf<DataError>([&] { ReadFoldScores(file); }),
            file.string() + ": key \"images\" must be a non-negative integer, got \"many\"");
  WriteText(file, R"({"fold": 0.5, "per_image": )" + per_image + "}");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldScores(file); }).find("key \"fold\" must be a non-negative integer, got 0.5"),
            std::string::npos);
  WriteText(file, R"({"images": 1, "per_image": )" + per_image + R"(, "per_imag": []})");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldScores(file); }).find(": unknown key \"per_imag\" in a fold result"),
            std::string::npos);
  WriteText(file, R"({"images": 1, "accuracy": {"0.25": 0.5}, "model_ms_per_image": 1, "ms_per_image": 1,
                      "train_wall_s": 1, "extra": 1})");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldResult(file); }).find("unknown key \"extra\""), std::string::npos);
  WriteText(file, "[]");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadFoldScores(file); }).find("not a fold result"), std::string::npos);
  // Absent, a file, a folder.
  EXPECT_FALSE(FoldResultExists(dir.path() / "fold1.json"));
  EXPECT_TRUE(FoldResultExists(file));
  fs::create_directories(dir.path() / "fold2.json");
  EXPECT_NE(ErrorOf<DataError>([&] { FoldResultExists(dir.path() / "fold2.json"); }).find("fold2.json: not a regular file"),
            std::string::npos);
}

TEST(FoldFile, ProtocolIsWrittenOnceAndAnotherIsRefused) {
  TempDir dir;
  const nlohmann::json protocol = {{"folds", 2}, {"split", "image"}, {"model", {{"pyramid", "afpn"}}}};
  CheckFoldProtocol(dir.path(), protocol);
  ASSERT_TRUE(fs::is_regular_file(ProtocolPath(dir.path())));
  const std::string stored = ReadFileToString(ProtocolPath(dir.path()));
  CheckFoldProtocol(dir.path(), protocol);  // the same: accepted
  EXPECT_EQ(ReadProtocol(dir.path()), protocol);
  nlohmann::json other = protocol;
  other["model"]["pyramid"] = "fpn";
  const std::string message = ErrorOf<DataError>([&] { CheckFoldProtocol(dir.path(), other); });
  EXPECT_NE(message.find("holds folds of another protocol (model/pyramid: \"afpn\" there, \"fpn\" now)"),
            std::string::npos)
      << message;
  EXPECT_EQ(ReadFileToString(ProtocolPath(dir.path())), stored);  // untouched
  // Fold files without a protocol are refused, not adopted.
  fs::remove(ProtocolPath(dir.path()));
  WriteText(FoldResultPath(dir.path(), 0), "{}");
  EXPECT_NE(ErrorOf<DataError>([&] { CheckFoldProtocol(dir.path(), protocol); }).find("holds fold0.json but no protocol.json"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(ProtocolPath(dir.path())));
}

TEST(FoldFile, ReadProtocolNeedsAFoldCount) {
  TempDir dir;
  EXPECT_NE(ErrorOf<DataError>([&] { ReadProtocol(dir.path() / "missing"); }).find("is not a folder"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([&] { ReadProtocol(dir.path()); }).find("has no protocol.json"), std::string::npos);
  WriteText(ProtocolPath(dir.path()), R"({"folds": 0})");
  EXPECT_NE(ErrorOf<DataError>([&] { ReadProtocol(dir.path()); }).find("no \"folds\" count"), std::string::npos);
}

TEST(FoldFile, JsonDifferencesListsEveryLeafInKeyOrder) {
  const nlohmann::json a = {{"x", 1}, {"m", {{"p", "afpn"}, {"q", 2}}}};
  const nlohmann::json b = {{"x", 1}, {"m", {{"p", "fpn"}}}, {"y", true}};
  const std::vector<JsonDifference> d = JsonDifferences(a, b);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].key, "m/p");
  EXPECT_EQ(d[0].AText(), "\"afpn\"");
  EXPECT_EQ(d[1].key, "m/q");
  EXPECT_EQ(d[1].BText(), "absent");
  EXPECT_EQ(d[2].key, "y");
  EXPECT_EQ(d[2].AText(), "absent");
  EXPECT_TRUE(JsonDifferences(a, a).empty());
}

// ------------------------------------------------------------------ CrossValidate's refusals (before any training)

std::vector<LabeledImage> FourImages() {
  std::vector<LabeledImage> images(4);
  for (int i = 0; i < 4; ++i) {
    images[i].name = "pcd010" + std::to_string(i);
    images[i].id = 100 + i;
    images[i].group = "crops";
  }
  return images;
}

TEST(CrossValidate, RefusesAWorkFolderOfAnotherProtocolBeforeTraining) {
  TempDir dir;
  CrossValidationParams params;
  params.folds = 2;
  params.work = dir.path() / "work";
  fs::create_directories(params.work);
  WriteText(ProtocolPath(params.work), R"({"folds": 3})");
  const std::string message = ErrorOf<DataError>([&] { CrossValidate(params, FourImages()); });
  EXPECT_NE(message.find("holds folds of another protocol (data"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(FoldCheckpointPath(params.work, 0)));
  // The protocol it would write is the one FoldProtocol gives.
  const std::vector<Fold> folds = MakeFolds(ImageIds(FourImages()), 2, params.split, params.train.seed,
                                            ImageGroups(FourImages()));
  const nlohmann::json protocol = FoldProtocol(FourImages(), params.model, params.train, params.split, folds);
  EXPECT_EQ(protocol.at("data"), (nlohmann::json{{"crops", 4}}));
  EXPECT_EQ(protocol.at("split"), "image");
  EXPECT_FALSE(protocol.at("train").contains("threads"));
}

// Training-only images (--train-extra) are part of the protocol, by folder, and never cut into folds;
// without them the protocol has no such key (work folders written before it still match).
TEST(CrossValidate, TrainExtraIsPartOfTheProtocolOnly) {
  TempDir dir;
  CrossValidationParams params;
  params.folds = 2;
  const std::vector<Fold> folds = MakeFolds(ImageIds(FourImages()), 2, params.split, params.train.seed,
                                            ImageGroups(FourImages()));
  std::vector<LabeledImage> extra = FourImages();
  for (LabeledImage& im : extra) im.group = "synth";
  extra.pop_back();
  const nlohmann::json plain = FoldProtocol(FourImages(), params.model, params.train, params.split, folds);
  const nlohmann::json with = FoldProtocol(FourImages(), params.model, params.train, params.split, folds, extra);
  EXPECT_FALSE(plain.contains("train_extra"));
  EXPECT_EQ(with.at("train_extra"), (nlohmann::json{{"synth", 3}}));
  EXPECT_EQ(with.at("test_ids"), plain.at("test_ids"));  // the folds are the same
  EXPECT_EQ(with.at("data"), plain.at("data"));
  // A work folder of the plain protocol refuses a run with extra training images, and back.
  CheckFoldProtocol(dir.path(), plain);
  const std::string message = ErrorOf<DataError>([&] { CheckFoldProtocol(dir.path(), with); });
  EXPECT_NE(message.find("another protocol"), std::string::npos) << message;
}

TEST(CrossValidate, RescoreNeedsFinishedFolds) {
  TempDir dir;
  CrossValidationParams params;
  params.folds = 2;
  params.rescore = true;
  params.work = dir.path() / "none";
  EXPECT_NE(ErrorOf<DataError>([&] { CrossValidate(params, FourImages()); }).find("--rescore: " + params.work.string() +
                                                                         " has no protocol.json"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(params.work));
  // A protocol but no fold: nothing to score again.
  params.work = dir.path() / "empty";
  fs::create_directories(params.work);
  const std::vector<Fold> folds = MakeFolds(ImageIds(FourImages()), 2, params.split, params.train.seed,
                                            ImageGroups(FourImages()));
  CheckFoldProtocol(params.work, FoldProtocol(FourImages(), params.model, params.train, params.split, folds));
  EXPECT_NE(ErrorOf<DataError>([&] { CrossValidate(params, FourImages()); }).find("has no finished fold"), std::string::npos);
}

TEST(CrossValidate, TrainExtraSharingAnIdIsRefusedBeforeAnythingIsWritten) {
  TempDir dir;
  CrossValidationParams params;
  params.folds = 2;
  params.work = dir.path() / "work";
  params.train_extra = FourImages();
  params.train_extra.resize(1);
  params.train_extra[0].group = "synth";
  const std::string message = ErrorOf<DataError>([&] { CrossValidate(params, FourImages()); });
  EXPECT_NE(message.find("--train-extra image synth/pcd0100 shares id 100 with a --data image"), std::string::npos)
      << message;
  EXPECT_FALSE(fs::exists(params.work));
}

// A finished fold scored with another lever is not pooled with this run's: the one-line error
// names both, before any training.
TEST(CrossValidate, FinishedFoldsOfAnotherVariantAreRefused) {
  TempDir dir;
  CrossValidationParams params;
  params.folds = 2;
  params.work = dir.path() / "work";
  fs::create_directories(params.work);
  const std::vector<Fold> folds = MakeFolds(ImageIds(FourImages()), 2, params.split, params.train.seed,
                                            ImageGroups(FourImages()));
  CheckFoldProtocol(params.work, FoldProtocol(FourImages(), params.model, params.train, params.split, folds));
  WriteFoldResult(FoldResultPath(params.work, 0), {{"fold", 0},
                                                   {"images", 2},
                                                   {"accuracy", {{"0.25", 0.5}}},
                                                   {"model_ms_per_image", 1.0},
                                                   {"ms_per_image", 1.0},
                                                   {"train_wall_s", 1.0},
                                                   {"variant", "fused"}});
  const std::string message = ErrorOf<DataError>([&] { CrossValidate(params, FourImages()); });
  EXPECT_NE(message.find("was scored as \"fused\", this run scores \"stage1\""), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(FoldCheckpointPath(params.work, 1)));
}

TEST(CrossValidate, ParamsAreChecked) {
  CrossValidationParams params;
  params.work = "w";
  params.folds = 1;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params.folds = 2;
  params.work.clear();
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params.work = "w";
  params.Validate();
}

// ------------------------------------------------------------------ model lookup

TEST(ModelLookup, FlagThenEnvironmentThenCandidatesInOrder) {
  TempDir dir;
  const fs::path installed = dir.path() / "installed.pt", source = dir.path() / "source.pt";
  const fs::path env = dir.path() / "env.pt";
  WriteText(source, "x");
  WriteText(env, "x");
  ModelSearch search;
  search.candidates = {installed, source};
  EXPECT_EQ(ResolveModelPath(search), source);  // the first existing candidate
  WriteText(installed, "x");
  EXPECT_EQ(ResolveModelPath(search), installed);
  search.env_model = "";  // set but empty: skipped
  EXPECT_EQ(ResolveModelPath(search), installed);
  search.env_model = env.string();
  EXPECT_EQ(ResolveModelPath(search), env);
  search.explicit_model = dir.path() / "not-checked.pt";  // the flag is taken as given
  EXPECT_EQ(ResolveModelPath(search), dir.path() / "not-checked.pt");
}

TEST(ModelLookup, ErrorsNameWhatWasTried) {
  TempDir dir;
  ModelSearch search;
  search.env_model = (dir.path() / "gone.pt").string();
  EXPECT_EQ(ErrorOf<DataError>([&] { ResolveModelPath(search); }), "GRASPKIT_MODEL=" + search.env_model.value() + ": no such file");
  search.env_model.reset();
  search.candidates = {dir.path() / "a.pt", dir.path() / "b.pt"};
  EXPECT_EQ(ErrorOf<DataError>([&] { ResolveModelPath(search); }),
            "no model given and no default model found (tried $GRASPKIT_MODEL and " + (dir.path() / "a.pt").string() +
                " " + (dir.path() / "b.pt").string() + "); pass --model or train one with `graspkit train`");
}

TEST(ModelLookup, ModelFileIsCheckedUpFront) {
  TempDir dir;
  const std::filesystem::path model = dir.path() / "m.pt";
  EXPECT_EQ(ErrorOf<DataError>([&] { ResolveModelFile(model.string()); }),
            "--model: no such model file: " + model.string());
  WriteText(model, "x");
  EXPECT_EQ(ResolveModelFile(model.string()), model);
}

TEST(ModelLookup, DefaultSearchEndsInTheSourceTree) {
  const ModelSearch search = DefaultModelSearch("given.pt");
  EXPECT_EQ(search.explicit_model, "given.pt");
  ASSERT_FALSE(search.candidates.empty());
  EXPECT_EQ(search.candidates.back().filename(), "default.pt");
  EXPECT_EQ(search.candidates.back().parent_path().filename(), "models");
  EXPECT_EQ(ResolveModelPath(std::string("given.pt")), "given.pt");
}

}  // namespace
}  // namespace graspkit::nets
