// graspkit compare: paired comparison of two eval --folds work folders, on hand-written folds; and
// graspkit folds-export, which copies a work folder's fold files without the ground truth.
#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

nlohmann::json Protocol(const std::string& pyramid) {
  return {{"data", {{"crops", 6}}},
          {"folds", 2},
          {"split", "image"},
          {"test_ids", {{1, 2, 3}, {4, 5, 6}}},
          {"model", {{"pyramid", pyramid}, {"backbone_depth", 18}}},
          {"train", {{"epochs", 30}}}};
}

// Writes protocol.json and, for each fold given, foldK.json with these IoUs for images 1.. of it.
void WriteRun(const std::filesystem::path& work, const nlohmann::json& protocol,
              const std::vector<std::vector<double>>& folds, bool per_image = true) {
  std::filesystem::create_directories(work);
  std::ofstream(work / "protocol.json") << protocol.dump(2);
  for (size_t f = 0; f < folds.size(); ++f) {
    nlohmann::json list = nlohmann::json::array();
    for (size_t i = 0; i < folds[f].size(); ++i) {
      const int id = static_cast<int>(3 * f + i + 1);
      list.push_back({{"folder", "crops"}, {"name", "pcd010" + std::to_string(id)}, {"id", id}, {"iou", folds[f][i]}});
    }
    nlohmann::json result = {{"fold", f}, {"images", folds[f].size()}};
    if (per_image) result["per_image"] = list;
    std::ofstream(work / ("fold" + std::to_string(f) + ".json")) << result.dump(2);
  }
}

class CompareCli : public ::testing::Test {
 protected:
  // compare reads the fold files through graspkit::nets: a build without it has no compare.
  void SetUp() override {
    if (RunLab("compare a b").err.find("built without the detector") != std::string::npos) {
      GTEST_SKIP() << "built without the detector (-DGRASPKIT_WITH_NETS=OFF)";
    }
  }
  std::string A() const { return Quote((dir_.path() / "a").string()); }
  std::string B() const { return Quote((dir_.path() / "b").string()); }
  TempDir dir_;
};

TEST_F(CompareCli, PairsImagesPerFoldAndPooled) {
  // Fold 0: A right on all 3, B on 1 (IoU 0.6); fold 1: A right on 1 (IoU 0.32: right at 0.25 and
  // 0.30 only), B on 2.
  WriteRun(dir_.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}, {0.32, 0.0, 0.1}});
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}, {0.8, 0.7, 0.0}});
  const RunResult r = RunLab("compare " + A() + " " + B() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["folds_compared"], nlohmann::json({0, 1}));
  EXPECT_EQ(j["images"], 6);
  ASSERT_EQ(j["protocol_differences"].size(), 1u);
  EXPECT_EQ(j["protocol_differences"][0]["key"], "model/pyramid");
  EXPECT_EQ(j["protocol_differences"][0]["a"], "afpn");
  const nlohmann::json& t = j["thresholds"]["0.25"];
  EXPECT_EQ(t["only_a"], 2);  // fold 0: images 2 and 3
  EXPECT_EQ(t["only_b"], 1);  // fold 1: image 5
  EXPECT_EQ(t["both"], 2);
  EXPECT_EQ(t["neither"], 1);
  EXPECT_NEAR(t["difference"].get<double>(), 1.0 / 6, 1e-12);
  EXPECT_NEAR(t["p_value"].get<double>(), 1.0, 1e-12);
  ASSERT_EQ(t["per_fold"].size(), 2u);
  EXPECT_EQ(t["per_fold"][0]["only_a"], 2);
  EXPECT_NEAR(t["per_fold"][0]["accuracy_a"].get<double>(), 1.0, 1e-12);
  // At J > 0.35 (and 0.40) A loses fold 1's 0.32 and fold 0's 0.3.
  EXPECT_NEAR(j["thresholds"]["0.40"]["accuracy_a"].get<double>(), 2.0 / 6, 1e-12);

  const RunResult text = RunLab("compare " + A() + " " + B());
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("model/pyramid (A \"afpn\", B \"fpn\")"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("folds compared: 2 of 2"), std::string::npos) << text.out;
  // The pooled J > 0.25 row: 6 images, A 4/6, B 3/6, +16.7 points, only A 2, only B 1, p 1.
  EXPECT_NE(text.out.find("all         6   0.667   0.500   +16.7"), std::string::npos) << text.out;
}

TEST_F(CompareCli, ComparesOnlyTheFoldsFinishedInBoth) {
  WriteRun(dir_.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}, {0.32, 0.0, 0.1}});
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}});
  const RunResult r = RunLab("compare " + A() + " " + B() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["folds_compared"], nlohmann::json({0}));
  EXPECT_EQ(r.json()["images"], 3);
}

TEST_F(CompareCli, RefusesWhatCannotBePaired) {
  WriteRun(dir_.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}});
  // Other test images: not a paired comparison.
  nlohmann::json other = Protocol("fpn");
  other["test_ids"] = {{1, 2, 4}, {3, 5, 6}};
  WriteRun(dir_.path() / "b", other, {{0.6, 0.1, 0.2}});
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "test_ids/0/2 is 3 in ");
  // The same protocol, but a fold's scored images differ.
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1}});
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "crops/pcd0103 is scored in");
  // Malformed per-image lists name the file.
  nlohmann::json bad = {{"per_image", {{{"folder", 5}, {"name", "x"}, {"id", 1}, {"iou", 0.5}}}}};
  std::ofstream(dir_.path() / "b" / "fold0.json") << bad.dump();
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "fold0.json: malformed per_image entry");
  std::ofstream(dir_.path() / "b" / "fold0.json") << R"({"per_image": null})";
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "fold0.json: key \"per_image\" must be a list");
  // Folds written before per-image scores were kept: says how to add them.
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}}, false);
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "--rescore");
  // No fold finished in both.
  std::filesystem::remove_all(dir_.path() / "b");
  WriteRun(dir_.path() / "b", Protocol("fpn"), {});
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "no fold is finished in both");
  // Not a work folder; a missing folder; a corrupt fold file.
  std::filesystem::remove(dir_.path() / "b" / "protocol.json");
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "has no protocol.json");
  ExpectOneLineError(RunLab("compare " + A() + " " + Quote((dir_.path() / "none").string())), 1,
                     "is not a folder");
  std::ofstream(dir_.path() / "a" / "fold0.json") << "{\"per_image\": [";
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}});
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, "fold0.json");
  ExpectOneLineError(RunLab("compare " + A()), 2, "B is required");
}

// A fold file that cannot be read, or holds what no fold result holds, is an error: it used to
// be left out (or read in part), and the comparison ran on fewer images with exit 0.
TEST_F(CompareCli, StrictAboutFoldFiles) {
  WriteRun(dir_.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}, {0.32, 0.0, 0.1}});
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}, {0.8, 0.7, 0.0}});
  ASSERT_EQ(RunLab("compare " + A() + " " + B()).code, 0);
  const std::filesystem::path fold1 = dir_.path() / "b" / "fold1.json";
  // A folder where fold1.json should be.
  std::filesystem::remove(fold1);
  std::filesystem::create_directories(fold1);
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1, fold1.string() + ": not a regular file");
  std::filesystem::remove(fold1);
  // A field of the wrong type.
  WriteRun(dir_.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}, {0.8, 0.7, 0.0}});
  std::ifstream in(fold1);
  nlohmann::json result = nlohmann::json::parse(in);
  in.close();
  result["images"] = "many";
  std::ofstream(fold1) << result.dump();
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1,
                     fold1.string() + ": key \"images\" must be a non-negative integer, got \"many\"");
  // An unknown key (a misspelling of per_image, say).
  result["images"] = 3;
  result["per_images"] = result["per_image"];
  std::ofstream(fold1) << result.dump();
  ExpectOneLineError(RunLab("compare " + A() + " " + B()), 1,
                     fold1.string() + ": unknown key \"per_images\" in a fold result");
}

// Fold results as graspkit eval --folds writes them: every summary key, and per_image entries
// with the miss detail (the ground truth "gt" among it).
void WriteDetailedRun(const std::filesystem::path& work) {
  std::filesystem::create_directories(work);
  std::ofstream(work / "protocol.json") << Protocol("afpn").dump(2) << "\n";
  const nlohmann::json grasp = {{"x", 100.0}, {"y", 80.0}, {"w", 40.0}, {"h", 20.0}, {"theta_deg", 10.0}};
  for (int f = 0; f < 2; ++f) {
    nlohmann::json list = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) {
      const int id = 3 * f + i + 1;
      nlohmann::json e = {{"folder", "crops"},
                          {"name", "pcd010" + std::to_string(id)},
                          {"id", id},
                          {"iou", i == 0 ? 0.8 : 0.1},
                          {"miss", i == 0 ? "hit" : "wrong_place"},
                          {"top1", grasp},
                          {"gt", grasp},
                          {"top_k_iou", {{"1", 0.1}, {"3", 0.2}, {"5", 0.3}}}};
      list.push_back(e);
    }
    const nlohmann::json result = {{"fold", f},
                                   {"images", 3},
                                   {"accuracy", {{"0.25", 1.0 / 3}}},
                                   {"model_ms_per_image", 1.5},
                                   {"ms_per_image", 2.0},
                                   {"train_wall_s", 60.0},
                                   {"per_folder", {{"crops", {{"images", 3}}}}},
                                   {"per_image", list}};
    std::ofstream(work / ("fold" + std::to_string(f) + ".json")) << result.dump(2) << "\n";
    std::ofstream(work / ("fold" + std::to_string(f) + ".pt")) << "checkpoint";
  }
}

nlohmann::json ReadJson(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Whether `j` holds a key "gt" at any depth.
bool HasGt(const nlohmann::json& j) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k == "gt" || HasGt(v)) return true;
    }
  }
  if (j.is_array()) {
    for (const nlohmann::json& v : j) {
      if (HasGt(v)) return true;
    }
  }
  return false;
}

TEST_F(CompareCli, FoldsExportDropsTheGroundTruthAndCompareReadsTheCopy) {
  const std::filesystem::path work = dir_.path() / "a", out = dir_.path() / "export";
  WriteDetailedRun(work);
  const RunResult r = RunLab("folds-export " + A() + " -o " + Quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 of 2 fold files"), std::string::npos) << r.out;
  // protocol.json and the fold results, no checkpoint.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(out))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"fold0.json", "fold1.json", "protocol.json"}));
  EXPECT_EQ(ReadText(out / "protocol.json"), ReadText(work / "protocol.json"));
  for (const char* fold : {"fold0.json", "fold1.json"}) {
    const nlohmann::json copy = ReadJson(out / fold);
    EXPECT_FALSE(HasGt(copy)) << fold;
    EXPECT_EQ(ReadText(out / fold).find("\"gt\""), std::string::npos) << fold;
    nlohmann::json expected = ReadJson(work / fold);  // nothing else changed
    for (nlohmann::json& e : expected["per_image"]) e.erase("gt");
    EXPECT_EQ(copy, expected) << fold;
  }
  // The copy still compares (with the original: the same run) and its miss classes still pool.
  const RunResult c = RunLab("compare " + A() + " " + Quote(out.string()) + " --json");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(c.json()["folds_compared"], nlohmann::json({0, 1}));
  EXPECT_EQ(c.json()["images"], 6);
  EXPECT_TRUE(c.json()["protocol_differences"].empty());
  EXPECT_EQ(c.json()["thresholds"]["0.25"]["difference"], 0.0);
  const RunResult m = RunLab("misses " + Quote(out.string()) + " --json");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(m.json()["classes"]["wrong_place"], 4);
}

TEST_F(CompareCli, FoldsExportRefusesWhatItCannotWrite) {
  const std::filesystem::path work = dir_.path() / "a", out = dir_.path() / "export";
  WriteDetailedRun(work);
  // Into the work folder itself, or a folder that holds anything.
  ExpectOneLineError(RunLab("folds-export " + A() + " -o " + A()), 1, "is the work folder itself");
  ExpectOneLineError(RunLab("folds-export " + A() + " -o " + Quote((work / ".").string())), 1,
                     "is the work folder itself");
  std::filesystem::create_directories(out);
  std::ofstream(out / "notes.txt") << "x";
  ExpectOneLineError(RunLab("folds-export " + A() + " -o " + Quote(out.string())), 1, "is not empty");
  std::filesystem::remove(out / "notes.txt");
  // An empty folder is fine.
  ASSERT_EQ(RunLab("folds-export " + A() + " -o " + Quote(out.string())).code, 0);
  // Not a work folder, no finished fold, a malformed fold file: nothing is written.
  const std::filesystem::path none = dir_.path() / "none";
  ExpectOneLineError(RunLab("folds-export " + B() + " -o " + Quote(none.string())), 1,
                     "is not a folder");
  WriteRun(dir_.path() / "b", Protocol("fpn"), {});
  ExpectOneLineError(RunLab("folds-export " + B() + " -o " + Quote(none.string())), 1,
                     "has no finished fold");
  std::ofstream(work / "fold1.json") << R"({"images": 3})";
  ExpectOneLineError(RunLab("folds-export " + A() + " -o " + Quote(none.string())), 1, "fold1.json");
  EXPECT_FALSE(std::filesystem::exists(none));
  ExpectOneLineError(RunLab("folds-export " + A()), 2, "--out is required");
}

}  // namespace
}  // namespace graspkit::test
