// Issue 14, the parser rows, through the commands a user runs: deep and duplicated JSON, huge
// values in errors, hostile label text, non-decimal label numbers, out-of-range corners and
// corrupt PNGs. Every one must fail with exit 1 and one short, printable line.
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The error line holds only printable ASCII (besides its final newline) and is short.
void ExpectPrintableAndShort(const RunResult& r, std::size_t max_size = 300) {
  EXPECT_LT(r.err.size(), max_size) << r.err;
  for (std::size_t i = 0; i + 1 < r.err.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(r.err[i]);
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "byte " << int(c) << " at " << i << " in: " << r.err;
  }
}

class ParsersCli : public ::testing::Test {
 protected:
  void SetUp() override { WriteSample(tmp_.path(), 11, true); }
  std::string Data() const { return " --data " + Quote(tmp_.path()); }
  std::string Rgb() const { return Quote(tmp_.path() / "pcd0011r.png"); }
  fs::path Path(const std::string& name) const { return tmp_.path() / name; }
  std::string Draw(const std::string& labels, const std::string& flags = "") const {
    return "draw " + flags + Rgb() + " " + Quote(Path(labels)) + " -o " + Quote(Path("out.png"));
  }
  TempDir tmp_;
};

// Row 1: ~100k-deep JSON crashed every JSON reader.
TEST_F(ParsersCli, DeepJsonIsOneLineNotACrash) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  WriteText(Path("pred.json"), "{\"pcd0011\": " + deep + "}");
  RunResult r = RunGraspkit("score --pred " + Quote(Path("pred.json")) + Data());
  ExpectOneLineError(r, 1, "pred.json: JSON nested deeper than 200 levels");
  WriteText(Path("g.json"), deep);
  ExpectOneLineError(RunGraspkit(Draw("g.json", "--json ")), 1, "g.json: JSON nested deeper than 200 levels");
  WriteText(Path("cam.json"), "{\"fx\": " + std::string(100000, '['));
  r = RunGraspkit("pose --grasp '30 20 20 6 0' --depth " + Quote(Path("pcd0011d.tiff")) + " --camera " +
                  Quote(Path("cam.json")) + " --hand-eye " + Quote(Path("X_BC.json")));
  ExpectOneLineError(r, 1, "cam.json: JSON nested deeper than 200 levels");
  EXPECT_FALSE(fs::exists(Path("out.png")));
}

// Row 2: a 10k-element value in an error gave a 20 KB line.
TEST_F(ParsersCli, HugeValuesAreShortenedInErrors) {
  std::string big = "[";
  for (int k = 0; k < 10000; ++k) big += (k ? "," : "") + std::to_string(k);
  big += "]";
  WriteText(Path("pred.json"),
            "{\"pcd0011\": [{\"x\": " + big + ", \"y\": 2, \"w\": 3, \"h\": 4, \"theta_deg\": 0}]}");
  RunResult r = RunGraspkit("score --pred " + Quote(Path("pred.json")) + Data());
  ExpectOneLineError(r, 1, "key \"x\" must be a number, got [0,1,2,");
  ExpectPrintableAndShort(r);
  WriteText(Path("g.json"), "[" + big + "]");
  r = RunGraspkit(Draw("g.json", "--json "));
  ExpectOneLineError(r, 1, "expected a JSON object, got [0,1,2,");
  ExpectPrintableAndShort(r);
}

// Row 5: a duplicated key was accepted, the last value winning.
TEST_F(ParsersCli, DuplicateKeysAreRejected) {
  WriteText(
      Path("pred.json"),
      "{\"pcd0011\": [], \"pcd0011\": [{\"x\": 20, \"y\": 23, \"w\": 20, \"h\": 6, \"theta_deg\": 0}]}");
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(Path("pred.json")) + Data()), 1,
                     "pred.json: duplicate key \"pcd0011\"");
  WriteText(Path("cam.json"),
            "{\"fx\": 600, \"fy\": 600, \"cx\": 32, \"cy\": 24, \"width\": 64, \"height\": 48, \"fx\": 6}");
  const RunResult r =
      RunGraspkit("pose --grasp '30 20 20 6 0' --depth " + Quote(Path("pcd0011d.tiff")) + " --camera " +
                  Quote(Path("cam.json")) + " --hand-eye " + Quote(Path("X_BC.json")));
  ExpectOneLineError(r, 1, "cam.json: duplicate key \"fx\"");
}

// Rows 8, 10, 20: the label parser, through draw and dataset.
TEST_F(ParsersCli, LabelFilesWithBadNumbersOrBytesAreOneEscapedLine) {
  WriteText(Path("hex.txt"), "10 20\n0x1A 20\n30 26\n10 26\n");
  ExpectOneLineError(RunGraspkit(Draw("hex.txt")), 1, "hex.txt:2: expected two decimal numbers");
  WriteText(Path("nul.txt"), std::string("10 20\n30 20\0garbage\n30 26\n10 26\n", 32));
  RunResult r = RunGraspkit(Draw("nul.txt"));
  ExpectOneLineError(r, 1,
                     "nul.txt:2: expected two decimal numbers \"x y\" (or NaN), got \"30 20\\x00garbage\"");
  WriteText(Path("esc.txt"), "\x1b[2J\x1b[31m\xff\xfe 1\n" + std::string(10000, '7') + " 2\n");
  r = RunGraspkit(Draw("esc.txt"));
  ExpectOneLineError(
      r, 1,
      "esc.txt:1: expected two decimal numbers \"x y\" (or NaN), got \"\\x1B[2J\\x1B[31m\\xFF\\xFE 1\"");
  ExpectPrintableAndShort(r);
  // Corners at 1e308: dataset to-pred wrote "w": null before.
  WriteText(Path("pcd0011cpos.txt"), "10 20\n1e308 20\n30 26\n10 26\n");
  r = RunGraspkit("dataset to-pred " + Quote(tmp_.path()) + " -o " + Quote(Path("p.json")));
  ExpectOneLineError(r, 1, "pcd0011cpos.txt:2: coordinate out of range");
  EXPECT_FALSE(fs::exists(Path("p.json")));
  // The literal NaN of the data set is still skipped and counted.
  WriteText(Path("pcd0011cpos.txt"), "NaN NaN\nNaN NaN\nNaN NaN\nNaN NaN\n10 20\n30 20\n30 26\n10 26\n");
  r = RunGraspkit("dataset stats --json " + Quote(tmp_.path()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["skipped_nan"], 1);
  EXPECT_EQ(r.json()["positive"], 1);
}

// Row 9: a corrupt PNG made libpng print its own line before ours.
TEST_F(ParsersCli, CorruptPngIsOneLine) {
  cv::Mat img(48, 64, CV_8UC3);
  cv::RNG rng(9);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  std::vector<unsigned char> buf;
  ASSERT_TRUE(cv::imencode(".png", img, buf));
  const std::string png(buf.begin(), buf.end());
  const fs::path rgb = tmp_.path() / "pcd0011r.png";
  WriteText(rgb, png.substr(0, png.size() - 40));
  ExpectOneLineError(RunGraspkit(Draw("pcd0011cpos.txt")), 1,
                     "pcd0011r.png: corrupt PNG (chunk IDAT truncated)");
  std::string flipped = png;
  flipped[png.size() / 2] = static_cast<char>(flipped[png.size() / 2] ^ 1);
  WriteText(rgb, flipped);
  ExpectOneLineError(RunGraspkit(Draw("pcd0011cpos.txt")), 1,
                     "pcd0011r.png: corrupt PNG (chunk IDAT has a bad CRC)");
  EXPECT_FALSE(fs::exists(Path("out.png")));
  WriteText(rgb, png);
  const RunResult ok = RunGraspkit(Draw("pcd0011cpos.txt"));
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(Path("out.png")));
}

}  // namespace
}  // namespace graspkit::test
