// graspkit train / eval / detect / bench detect / bench train on a tiny synthetic folder (no shared data needed).
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/cli_util.h"
#include "graspkit/core/file_io.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

// A tiny detector so that each command runs in a second or two.
const std::string kTiny =
    " --width 0.125 --channels 16 --head-hidden 16 --input 64x64 --batch 2 --threads 1 --seed 3";

bool BuiltWithNets() { return RunLab("train --print-config").out.find("\"model\"") != std::string::npos; }

class NetsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!BuiltWithNets()) GTEST_SKIP() << "graspkit built without GRASPKIT_WITH_NETS";
    for (int id = 100; id < 104; ++id) WriteSample(dir_.path(), id, true);
  }
  TempDir dir_;
};

TEST_F(NetsCli, PrintConfigIsStrictJsonThatRoundTrips) {
  const RunResult r = RunLab("train --print-config --preset paper --pyramid fpn --input 640x480");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["model"]["backbone_depth"], 101);
  EXPECT_EQ(j["model"]["pyramid"], "fpn");
  EXPECT_EQ(j["train"]["lr"], 0.01);
  EXPECT_EQ(j["train"]["batch_size"], 12);
  std::ofstream(dir_.path() / "m.json") << j["model"].dump();
  const RunResult back = RunLab("train --print-config --model-config " + Quote((dir_.path() / "m.json").string()));
  ASSERT_EQ(back.code, 0) << back.err;
  EXPECT_EQ(back.json()["model"], j["model"]);
  nlohmann::json bad = j["model"];
  bad["backbone_dpeth"] = 18;
  std::ofstream(dir_.path() / "bad.json") << bad.dump();
  const RunResult e = RunLab("train --print-config --model-config " + Quote((dir_.path() / "bad.json").string()));
  EXPECT_EQ(e.code, 1);
  EXPECT_NE(e.err.find("unknown key \"backbone_dpeth\""), std::string::npos) << e.err;
}

TEST_F(NetsCli, TrainEvalDetectBench) {
  const std::string data = Quote(dir_.path().string());
  const std::string ckpt = Quote((dir_.path() / "m.pt").string());
  RunResult r = RunLab("train --data " + data + " -o " + ckpt + kTiny + " --epochs 2 --json -q --log " +
                            Quote((dir_.path() / "log.csv").string()) + " --plot " +
                            Quote((dir_.path() / "plot.png").string()));
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = r.json();
  EXPECT_TRUE(j["finished"].get<bool>());
  EXPECT_EQ(j["epochs_completed"], 2);
  EXPECT_EQ(j["monitor_set"], "train");
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "log.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "plot.png"));

  // Resume extends the same run; another architecture is refused with the differing key.
  r = RunLab("train --data " + data + " -o " + ckpt + kTiny + " --epochs 3 --resume --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["epochs_completed"], 3);
  r = RunLab("train --data " + data + " -o " + ckpt + kTiny + " --backbone 34 --epochs 4 --resume -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("backbone_depth: 18 vs 34"), std::string::npos) << r.err;

  const std::filesystem::path csv = dir_.path() / "scores.csv";
  const std::filesystem::path misses = dir_.path() / "misses";
  r = RunLab("eval --data " + data + " --model " + ckpt + " --eval-threads 1 --json -q --per-image " +
                  Quote(csv.string()) + " --misses " + Quote(misses.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  j = r.json();
  EXPECT_EQ(j["images"], 4);
  // Top-k beside the top-1 (top-1 is the accuracy itself), the miss classes, and their CSV.
  EXPECT_EQ(j["top_k"]["1"], j["accuracy"]);
  EXPECT_TRUE(j["top_k"]["5"].contains("0.40"));
  int classified = 0;
  for (const auto& [name, n] : j["misses"].items()) classified += n.get<int>();
  EXPECT_EQ(classified, 4);
  const std::string miss_rows = ReadFileToString(misses / "misses.csv");
  EXPECT_EQ(miss_rows.rfind("fold,folder,name,id,iou,miss,", 0), 0u) << miss_rows;
  EXPECT_EQ(std::count(miss_rows.begin(), miss_rows.end(), '\n'), 5) << miss_rows;
  EXPECT_EQ(std::filesystem::exists(misses / "misses.png"), j["misses"]["hit"].get<int>() < 4);
  const std::string rows = ReadFileToString(csv);
  EXPECT_EQ(rows.rfind("fold,folder,name,id,iou,correct_0.25,correct_0.30,correct_0.35,correct_0.40\n", 0), 0u) << rows;
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 5) << rows;
  EXPECT_NE(rows.find("\n-1,"), std::string::npos) << rows;  // no fold
  ExpectOneLineError(RunLab("eval --data " + data + " --model " + ckpt + " --rescore"), 2, "--rescore needs --folds");
  EXPECT_EQ(j["split"], "none");
  EXPECT_EQ(j["folds"], 0);
  for (const char* t : {"0.25", "0.30", "0.35", "0.40"}) EXPECT_TRUE(j["accuracy"].contains(t)) << t;
  EXPECT_GT(j["ms_per_image"].get<double>(), 0.0);
  EXPECT_GE(j["ms_per_image"].get<double>(), j["model_ms_per_image"].get<double>());

  const std::string rgb = Quote((dir_.path() / "pcd0100r.png").string());
  const std::string png = (dir_.path() / "det.png").string();
  r = RunLab("detect " + rgb + " --model " + ckpt + " --top 3 --threads 1 --json -o " + Quote(png));
  ASSERT_EQ(r.code, 0) << r.err;
  j = r.json();
  EXPECT_LE(j["grasps"].size(), 3u);
  EXPECT_TRUE(std::filesystem::exists(png));
  // The default model comes from $GRASPKIT_MODEL.
  r = RunLab("detect " + rgb + " --threads 1 --json");  // uses whatever default exists, or fails cleanly
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
  r = RunLab("detect " + rgb + " --model " + Quote((dir_.path() / "none.pt").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("checkpoint not found"), std::string::npos) << r.err;

  r = RunLab("bench detect --model " + ckpt + " --iterations 1 --threads 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = r.json();
  EXPECT_EQ(j["image"], "640x480");
  EXPECT_GT(j["resnet18_224_ms"].get<double>(), 0.0);
  EXPECT_GT(j["ratio_to_resnet18_224"].get<double>(), 0.0);
  EXPECT_EQ(j["zoom"]["mode"], "none");
  // The options' cost is timed the same way.
  r = RunLab("bench detect --model " + ckpt + " --iterations 1 --threads 1 --zoom pool --tta flips --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["zoom"]["mode"], "pool");
  EXPECT_EQ(r.json()["tta"], "flips");
}

TEST_F(NetsCli, BenchTrainTimesATrainingStep) {
  const std::string tiny = " --width 0.125 --channels 16 --head-hidden 16 --input 64x64 --threads 1";
  RunResult r = RunLab("bench train --iterations 1 --batch 1 --json" + tiny);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["image"], "640x480");
  EXPECT_EQ(j["canvas"], "64x64");
  EXPECT_EQ(j["batch"], 1);
  EXPECT_EQ(j["iterations"], 1);
  EXPECT_GT(j["step_ms"]["median"].get<double>(), 0.0);
  EXPECT_GE(j["step_ms"]["median"].get<double>(), j["step_ms"]["min"].get<double>());
  // The variants that were not kept are gone (docs/experiments/not-kept.md).
  ExpectOneLineError(RunLab("bench train --variants bf16" + tiny), 2, "--variants");
}

TEST_F(NetsCli, FoldsTrainAndTestEachFoldAndResume) {
  const std::string work = Quote((dir_.path() / "folds").string());
  const std::string cmd = "eval --data " + Quote(dir_.path().string()) + " --folds 2 --split object --epochs 1 --work " +
                          work + kTiny + " --eval-threads 1 --json -q";
  RunResult r = RunLab(cmd);
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = r.json();
  EXPECT_EQ(j["folds"], 2);
  EXPECT_EQ(j["folds_completed"], 2);
  EXPECT_EQ(j["split"], "object");
  EXPECT_EQ(j["images"], 4);
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "folds" / "fold1.json"));
  // Each fold keeps its images' scores, for graspkit compare; the summary does not repeat them.
  const nlohmann::json fold1 = nlohmann::json::parse(ReadFileToString(dir_.path() / "folds" / "fold1.json"));
  EXPECT_EQ(fold1["per_image"].size(), fold1["images"].get<size_t>());
  EXPECT_FALSE(j["per_fold"][0].contains("per_image"));
  // A second call reads the finished folds instead of training again.
  r = RunLab(cmd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["accuracy"], j["accuracy"]);
  // --rescore scores the checkpoints again: the same numbers, and the per-image lists come back
  // for folds written without them.
  nlohmann::json old_fold = fold1;
  old_fold.erase("per_image");
  std::ofstream(dir_.path() / "folds" / "fold1.json") << old_fold.dump(2);
  const std::string csv = (dir_.path() / "folds.csv").string();
  ExpectOneLineError(RunLab(cmd + " --per-image " + Quote(csv)), 1, "add --rescore");
  EXPECT_FALSE(std::filesystem::exists(csv));
  r = RunLab(cmd + " --rescore --per-image " + Quote(csv));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["accuracy"], j["accuracy"]);
  EXPECT_EQ(nlohmann::json::parse(ReadFileToString(dir_.path() / "folds" / "fold1.json")), fold1);
  const std::string rows = ReadFileToString(csv);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 5) << rows;
  // --rescore trains nothing: an unfinished fold stays unfinished.
  std::filesystem::rename(dir_.path() / "folds" / "fold1.json", dir_.path() / "fold1.json");
  r = RunLab(cmd + " --rescore");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["folds_completed"], 1);
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "folds" / "fold1.json"));
  std::filesystem::rename(dir_.path() / "fold1.json", dir_.path() / "folds" / "fold1.json");
  // A fold JSON the checkpoint does not reproduce is refused and left as it was.
  nlohmann::json wrong = fold1;
  wrong["accuracy"]["0.25"] = wrong["accuracy"]["0.25"].get<double>() == 1.0 ? 0.5 : 1.0;
  std::ofstream(dir_.path() / "folds" / "fold1.json") << wrong.dump(2);
  const std::string before = ReadFileToString(dir_.path() / "folds" / "fold1.json");
  ExpectOneLineError(RunLab(cmd + " --rescore"), 1, "does not reproduce the stored scores");
  EXPECT_EQ(ReadFileToString(dir_.path() / "folds" / "fold1.json"), before);
  std::ofstream(dir_.path() / "folds" / "fold1.json") << fold1.dump(2);
  // --rescore needs a work folder with finished folds.
  ExpectOneLineError(RunLab("eval --data " + Quote(dir_.path().string()) + " --folds 2 --split object --epochs 1" +
                                 kTiny + " --rescore -q --work " + Quote((dir_.path() / "nowhere").string())),
                     1, "has no protocol.json");
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "nowhere"));
  // A variant scored into a folder of its own (the same test images), which compare pairs with
  // the top-1 run; --score-into needs --variant.
  const std::string fused = Quote((dir_.path() / "folds-fused").string());
  ExpectOneLineError(RunLab(cmd + " --score-into " + fused), 2, "--variant");
  r = RunLab(cmd + " --variant fused --score-into " + fused);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["folds_completed"], 2);
  const nlohmann::json scored_protocol =
      nlohmann::json::parse(ReadFileToString(dir_.path() / "folds-fused" / "protocol.json"));
  EXPECT_EQ(scored_protocol["variant"], "fused");
  const nlohmann::json scored0 = nlohmann::json::parse(ReadFileToString(dir_.path() / "folds-fused" / "fold0.json"));
  EXPECT_EQ(scored0["variant"], "fused");
  EXPECT_TRUE(scored0.contains("angle_error_deg"));
  // A rerun keeps the folds scored already and scores only a missing one, the same way.
  const std::string scored1 = ReadFileToString(dir_.path() / "folds-fused" / "fold1.json");
  std::filesystem::remove(dir_.path() / "folds-fused" / "fold0.json");
  r = RunLab(cmd + " --variant fused --score-into " + fused);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["folds_completed"], 2);
  EXPECT_EQ(ReadFileToString(dir_.path() / "folds-fused" / "fold1.json"), scored1);
  const nlohmann::json again0 = nlohmann::json::parse(ReadFileToString(dir_.path() / "folds-fused" / "fold0.json"));
  EXPECT_EQ(again0["accuracy"], scored0["accuracy"]);
  EXPECT_EQ(again0["per_image"], scored0["per_image"]);
  r = RunLab("compare " + work + " " + fused + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  // Test-time augmentation scored into a folder of its own; --rescore cannot take it.
  const std::string flip = Quote((dir_.path() / "folds-flip").string());
  r = RunLab(cmd + " --tta flips --score-into " + flip);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(ReadFileToString(dir_.path() / "folds-flip" / "protocol.json"))["variant"],
            "stage1+tta-flips");
  ExpectOneLineError(RunLab(cmd + " --rescore --tta flips"), 2, "--tta");
  // --train-extra: only with --folds, and never an image of a --data id (its scene would be tested).
  ExpectOneLineError(RunLab("eval --data " + Quote(dir_.path().string()) + " --train-extra " +
                                 Quote(dir_.path().string()) + " -q"),
                     2, "--train-extra");
  ExpectOneLineError(RunLab(cmd + " --train-extra " + Quote(dir_.path().string())), 1,
                     "shares id");
  // The zoomed pass the same way (the tiny images are not magnified: the same scores).
  const std::string zoomed = Quote((dir_.path() / "folds-zoom").string());
  r = RunLab(cmd + " --zoom pool --score-into " + zoomed);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(ReadFileToString(dir_.path() / "folds-zoom" / "protocol.json"))["variant"],
            "stage1+zoom-pool-obj2.1");
  ExpectOneLineError(RunLab(cmd + " --rescore --zoom pool"), 2, "--zoom");
  ExpectOneLineError(RunLab(cmd + " --zoom replace --score-into " + zoomed), 2, "--zoom");  // removed
  // The folds keep top-k and each image's miss class: pooled by graspkit misses, image by image.
  EXPECT_TRUE(scored0.contains("top_k"));
  r = RunLab("misses " + work + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["images"], 4);
  EXPECT_EQ(r.json()["fold_files"].size(), 2u);
  r = RunLab("misses " + work);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrong_place"), std::string::npos) << r.out;
  // Without its checkpoint a fold cannot be scored again.
  std::filesystem::remove(dir_.path() / "folds" / "fold1.pt");
  ExpectOneLineError(RunLab(cmd + " --rescore"), 1, "fold1.pt is missing");
  // Another protocol in the same folder is refused, naming what differs; nothing is overwritten.
  const std::string protocol = ReadFileToString(dir_.path() / "folds" / "protocol.json");
  r = RunLab("eval --data " + Quote(dir_.path().string()) + " --folds 2 --split object --epochs 2 --work " + work +
                  kTiny + " --eval-threads 1 --json -q");
  ExpectOneLineError(r, 1, "train/epochs: 1 there, 2 now");
  EXPECT_EQ(ReadFileToString(dir_.path() / "folds" / "protocol.json"), protocol);
  EXPECT_NE(protocol.find("\"data\""), std::string::npos);
  // Fold results without a protocol are refused, not adopted.
  std::filesystem::remove(dir_.path() / "folds" / "protocol.json");
  r = RunLab(cmd);
  ExpectOneLineError(r, 1, "but no protocol.json");
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "folds" / "protocol.json"));
}

TEST_F(NetsCli, BadValuesAreUsageErrors) {
  RunResult r = RunLab("train --data " + Quote(dir_.path().string()) + " --backbone 19");
  EXPECT_EQ(r.code, 2);
  r = RunLab("train --data " + Quote(dir_.path().string()) + " --input 640by480");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("WIDTHxHEIGHT"), std::string::npos) << r.err;
  r = RunLab("train --data " + Quote(dir_.path().string()) + " --input 330x240");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("input_width"), std::string::npos) << r.err;
  r = RunLab("detect " + Quote((dir_.path() / "pcd0100r.png").string()) + " --model x.pt --device tpu");
  EXPECT_EQ(r.code, 2);
  const std::string data = " --data " + Quote(dir_.path().string());
  ExpectOneLineError(RunLab("train" + data + " --epochs 0"), 2, "--epochs: must be an integer > 0, got 0");
  ExpectOneLineError(RunLab("train" + data + " --batch x"), 2, "--batch: \"x\" is not a number");
  ExpectOneLineError(RunLab("eval" + data + " --folds 2 --split objects"), 2, "objects");
}

}  // namespace
}  // namespace graspkit::test
