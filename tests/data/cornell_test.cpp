#include "graspkit/data/cornell.h"

#include <cstdint>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "test_util.h"
#include "error_of.h"

namespace graspkit {
namespace {

using test::ErrorOf;
namespace fs = std::filesystem;

TEST(CornellParse, CrlfTrailingSpacesAndBlankLines) {
  const std::string text = "253 319.7 \r\n309 324 \r\n307 350 \r\n251 345.7\r\n\r\n";
  const RectangleFile f = ParseCornellRectangles(text, "t.txt");
  ASSERT_EQ(f.grasps.size(), 1u);
  EXPECT_EQ(f.skipped_nan, 0);
  EXPECT_NEAR(f.grasps[0].w, (std::hypot(56, 4.3) + std::hypot(56, 4.3)) / 2, 1e-9);
}

TEST(CornellParse, NanRectanglesAreSkippedAndCounted) {
  const std::string text = "NaN NaN\nNaN NaN\nNaN NaN\nNaN NaN\n0 0\n10 0\n10 5\n0 5\n";
  const RectangleFile f = ParseCornellRectangles(text, "t.txt");
  ASSERT_EQ(f.grasps.size(), 1u);
  EXPECT_EQ(f.skipped_nan, 1);
  EXPECT_NEAR(f.grasps[0].theta, 0.0, 1e-12);
}

TEST(CornellParse, EmptyFileGivesNothing) {
  EXPECT_TRUE(ParseCornellRectangles("", "t.txt").grasps.empty());
  EXPECT_TRUE(ParseCornellRectangles("\r\n  \n", "t.txt").grasps.empty());
}

TEST(CornellParse, MalformedLinesNameFileAndLine) {
  EXPECT_NE(ErrorOf<DataError>([] { ParseCornellRectangles("1 2\n3 x\n", "a.txt"); }).find("a.txt:2"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { ParseCornellRectangles("1 2 3\n", "a.txt"); }).find("\"1 2 3\""), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { ParseCornellRectangles("1 2\n3 4\n5 6\n", "a.txt"); }).find("3 corner line(s)"),
            std::string::npos);
}

TEST(CornellParse, OnlyPlainDecimalsAndTheLiteralNaN) {
  // Accepted: signs, a leading or trailing '.', exponents.
  const RectangleFile ok = ParseCornellRectangles("+1.5 -0\n.5e1 2.\n1E+1 1e1\n-1.25e-0 10\n", "t.txt");
  EXPECT_EQ(ok.grasps.size(), 1u);
  // Issue 14 row 20: strtod took hex, inf / nan spelt any way, and stopped at a NUL.
  for (const std::string bad : {"0x1A 5", "1 0x10", "inf 1", "1 -infinity", "nan 1", "NAN 1", "nan(1) 2",
                                "1e5x 2", "1 2e", "1 .", "- 1", "1,5 2", "1 2 3"}) {
    const std::string e = ErrorOf<DataError>([&] { ParseCornellRectangles("1 2\n" + bad + "\n", "a.txt"); });
    EXPECT_EQ(e, "a.txt:2: expected two decimal numbers \"x y\" (or NaN), got \"" + bad + "\"") << bad;
  }
  const std::string nul =
      ErrorOf<DataError>([] { ParseCornellRectangles(std::string("1 2\n3 4\0junk\n", 13), "a.txt"); });
  EXPECT_EQ(nul, "a.txt:2: expected two decimal numbers \"x y\" (or NaN), got \"3 4\\x00junk\"");
  // The literal NaN of the data set still marks a skipped rectangle, also mixed with numbers.
  const RectangleFile nan =
      ParseCornellRectangles("NaN NaN\n1 NaN\nNaN 2\nNaN NaN\n0 0\n10 0\n10 5\n0 5\n", "t.txt");
  EXPECT_EQ(nan.grasps.size(), 1u);
  EXPECT_EQ(nan.skipped_nan, 1);
}

TEST(CornellParse, CoordinatesMustBeFiniteAndInRange) {
  // Issue 14 row 8: corners at 1e308 gave w = inf, written as null downstream.
  const std::string huge =
      ErrorOf<DataError>([] { ParseCornellRectangles("0 0\n1e308 0\n1e308 5\n0 5\n", "pcd0100cpos.txt"); });
  EXPECT_EQ(huge.rfind("pcd0100cpos.txt:2: coordinate out of range", 0), 0u) << huge;
  EXPECT_NE(huge.find("\"1e308 0\""), std::string::npos) << huge;
  EXPECT_NE(
      ErrorOf<DataError>([] { ParseCornellRectangles("0 1e400\n", "t.txt"); }).find("t.txt:1: coordinate out of range"),
      std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] {
              ParseCornellRectangles("0 -1000001\n", "t.txt");
            }).find("t.txt:1: coordinate out of range"),
            std::string::npos);
  // The bound itself is fine, and the size derived from it finite.
  const RectangleFile edge = ParseCornellRectangles("-1e6 -1e6\n1e6 -1e6\n1e6 1e6\n-1e6 1e6\n", "t.txt");
  ASSERT_EQ(edge.grasps.size(), 1u);
  EXPECT_DOUBLE_EQ(edge.grasps[0].w, 2e6);
}

TEST(CornellParse, FileTextInErrorsIsEscapedAndShort) {
  // Issue 14 row 10: escape codes, NUL and binary bytes were echoed raw.
  const std::string e = ErrorOf<DataError>([] {
    ParseCornellRectangles(std::string("\x1b[2J\x1b]0;pwned\x07 \xff\xfe\0 ", 19) + std::string(5000, '9'),
                           "t.txt");
  });
  EXPECT_EQ(e.rfind("t.txt:1: expected two decimal numbers \"x y\" (or NaN), got "
                    "\"\\x1B[2J\\x1B]0;pwned\\x07 \\xFF\\xFE\\x00",
                    0),
            0u)
      << e;
  for (const char c : e) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << e;
  EXPECT_LT(e.size(), 150u);
}

// A 64x48 PNG with varied pixels (so IDAT is large), as bytes.
std::string PngBytes() {
  cv::Mat img(48, 64, CV_8UC3);
  cv::RNG rng(14);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  std::vector<unsigned char> buf;
  cv::imencode(".png", img, buf);
  return std::string(buf.begin(), buf.end());
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(CornellRead, CorruptPngsAreRejectedBeforeLibpngSeesThem) {
  // Issue 14 row 9: libpng printed its own line to stderr before ours.
  test::TempDir tmp;
  const fs::path png = tmp.path() / "x.png";
  const std::string good = PngBytes();
  WriteBytes(png, good);
  EXPECT_EQ(ReadRgbImage(png).size(), cv::Size(64, 48));
  const auto error = [&](const std::string& bytes) {
    WriteBytes(png, bytes);
    return ErrorOf<DataError>([&] { ReadRgbImage(png); });
  };
  // Cut inside IDAT (IEND is the last 12 bytes).
  EXPECT_EQ(error(good.substr(0, good.size() - 40)), png.string() + ": corrupt PNG (chunk IDAT truncated)");
  EXPECT_EQ(error(good.substr(0, good.size() - 12)),
            png.string() + ": corrupt PNG (no IEND chunk after IDAT)");
  EXPECT_EQ(error(good.substr(0, 20)), png.string() + ": corrupt PNG (chunk IHDR truncated)");
  EXPECT_EQ(error(good.substr(0, 8)), png.string() + ": corrupt PNG (no IEND chunk after signature)");
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x5A);
  EXPECT_EQ(error(flipped), png.string() + ": corrupt PNG (chunk IDAT has a bad CRC)");
  // A length field pointing past the end of the file.
  std::string long_chunk = good;
  long_chunk[8] = '\x7f';
  EXPECT_EQ(error(long_chunk), png.string() + ": corrupt PNG (chunk IHDR truncated)");
  // The depth reader checks too; other formats go to OpenCV as before.
  WriteBytes(png, good.substr(0, good.size() - 40));
  EXPECT_EQ(ErrorOf<DataError>([&] { ReadDepthImage(png); }), png.string() + ": corrupt PNG (chunk IDAT truncated)");
  WriteBytes(png, "GIF89a not a png");
  EXPECT_EQ(ErrorOf<DataError>([&] { ReadRgbImage(png); }), "cannot decode image " + png.string());
}

TEST(CornellScan, FlatAndFullLayoutsOnFixtures) {
  test::TempDir tmp;
  // Full layout: root/01 with two samples, one without depth or negatives; plus backgrounds/.
  fs::create_directories(tmp.path() / "01");
  fs::create_directories(tmp.path() / "backgrounds");
  test::WriteSample(tmp.path() / "01", 105, true);
  test::WriteSample(tmp.path() / "01", 103, false);
  const auto samples = ScanCornell(tmp.path());
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].name, "pcd0103");
  EXPECT_TRUE(samples[0].depth.empty());
  EXPECT_TRUE(samples[0].negative.empty());
  EXPECT_FALSE(samples[1].depth.empty());
  const CornellLabels labels = LoadLabels(samples[1]);
  EXPECT_EQ(labels.positive.size(), 2u);
  EXPECT_EQ(labels.negative.size(), 1u);
  const cv::Mat rgb = ReadRgb(samples[1]);
  EXPECT_EQ(rgb.size(), cv::Size(64, 48));
  const cv::Mat depth = ReadDepth(samples[1], rgb.size());
  EXPECT_EQ(depth.type(), CV_32FC1);
  EXPECT_NEAR(depth.at<float>(10, 10), 0.7f, 1e-6);
  // Flat layout: the sub-folder itself.
  EXPECT_EQ(ScanCornell(tmp.path() / "01").size(), 2u);
}

TEST(CornellScan, ErrorsNameTheProblem) {
  test::TempDir tmp;
  EXPECT_NE(ErrorOf<DataError>([&] { ScanCornell(tmp.path() / "nope"); }).find("not a folder"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([&] { ScanCornell(tmp.path()); }).find("no Cornell samples"), std::string::npos);
  test::WriteSample(tmp.path(), 7, true);
  fs::remove(tmp.path() / "pcd0007cpos.txt");
  EXPECT_NE(ErrorOf<DataError>([&] { ScanCornell(tmp.path()); }).find("pcd0007cpos.txt"), std::string::npos);
}

TEST(CornellRead, CorruptAndWrongSizeImages) {
  test::TempDir tmp;
  test::WriteSample(tmp.path(), 9, true);
  std::ofstream(tmp.path() / "pcd0009r.png") << "not a png";
  auto samples = ScanCornell(tmp.path());
  EXPECT_NE(ErrorOf<DataError>([&] { ReadRgb(samples[0]); }).find("cannot decode"), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([&] { ReadDepth(samples[0], cv::Size(640, 480)); }).find("expected 640x480"), std::string::npos);
  cv::imwrite((tmp.path() / "pcd0009d.tiff").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_NE(ErrorOf<DataError>([&] { ReadDepth(samples[0]); }).find("float32"), std::string::npos);
}

TEST(CornellScan, FoldersArePooledAndANameInTwoIsAnError) {
  test::TempDir tmp;
  fs::create_directories(tmp.path() / "a");
  fs::create_directories(tmp.path() / "b");
  test::WriteSample(tmp.path() / "a", 1, true);
  test::WriteSample(tmp.path() / "a", 3, true);
  test::WriteSample(tmp.path() / "b", 2, false);
  const auto pooled = ScanCornellFolders({tmp.path() / "a", tmp.path() / "b"});
  ASSERT_EQ(pooled.size(), 3u);
  EXPECT_EQ(pooled[0].name, "pcd0001");  // folder order, then each folder's
  EXPECT_EQ(pooled[1].name, "pcd0003");
  EXPECT_EQ(pooled[2].name, "pcd0002");
  test::WriteSample(tmp.path() / "b", 3, false);
  const std::string e = ErrorOf<DataError>([&] { ScanCornellFolders({tmp.path() / "a", tmp.path() / "b"}); });
  EXPECT_NE(e.find("pcd0003 appears twice: " + (tmp.path() / "a" / "pcd0003r.png").string() + " and " +
                   (tmp.path() / "b" / "pcd0003r.png").string()),
            std::string::npos)
      << e;
  EXPECT_NE(ErrorOf<DataError>([&] { ScanCornellFolders({}); }).find("no Cornell folder"), std::string::npos);
}

// A 16-bit depth image in millimetres, as RealSense, Azure Kinect and ROS drivers write it.
TEST(DepthRead, SixteenBitPngNeedsAScale) {
  test::TempDir tmp;
  cv::Mat mm(48, 64, CV_16UC1, cv::Scalar(700));
  mm.at<uint16_t>(5, 7) = 0;        // no reading
  mm.at<uint16_t>(6, 8) = 65535;    // the largest value
  mm.at<uint16_t>(10, 20) = 1234;
  const fs::path png = tmp.path() / "d.png";
  ASSERT_TRUE(cv::imwrite(png.string(), mm));
  DepthReadOptions options;
  options.scale = 0.001;
  const cv::Mat m = ReadDepthImage(png, cv::Size(64, 48), options);
  ASSERT_EQ(m.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), 0.7f);
  EXPECT_EQ(m.at<float>(5, 7), 0.0f);
  EXPECT_FLOAT_EQ(m.at<float>(6, 8), 65.535f);
  EXPECT_FLOAT_EQ(m.at<float>(10, 20), 1.234f);
  // Without a scale: the message says what to give.
  EXPECT_EQ(ErrorOf<DataError>([&] { ReadDepthImage(png); }),
            png.string() + ": 16-bit depth needs the depth scale (metres per unit, e.g. 0.001 for millimetres)");
  options.scale_name = "--depth-scale";
  options.scale = 0;
  EXPECT_NE(ErrorOf<DataError>([&] { ReadDepthImage(png, {}, options); }).find("needs --depth-scale"), std::string::npos);
  // The size is still checked.
  options.scale = 0.001;
  EXPECT_NE(ErrorOf<DataError>([&] { ReadDepthImage(png, cv::Size(640, 480), options); }).find("expected 640x480"),
            std::string::npos);
}

TEST(DepthRead, BadScalesAndTypesAreRefused) {
  test::TempDir tmp;
  const fs::path png = tmp.path() / "d.png", rgb16 = tmp.path() / "rgb16.png", tiff = tmp.path() / "d.tiff";
  ASSERT_TRUE(cv::imwrite(png.string(), cv::Mat(4, 4, CV_16UC1, cv::Scalar(700))));
  ASSERT_TRUE(cv::imwrite(rgb16.string(), cv::Mat(4, 4, CV_16UC3, cv::Scalar(700, 700, 700))));
  ASSERT_TRUE(cv::imwrite(tiff.string(), cv::Mat(4, 4, CV_32FC1, cv::Scalar(700))));
  for (const double bad : {-0.001, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    DepthReadOptions options;
    options.scale = bad;
    EXPECT_THROW(ReadDepthImage(png, {}, options), std::invalid_argument) << bad;
  }
  DepthReadOptions mm;
  mm.scale = 0.001;
  const std::string e = ErrorOf<DataError>([&] { ReadDepthImage(rgb16, {}, mm); });
  EXPECT_NE(e.find("got 3 channel(s) of 16-bit unsigned"), std::string::npos) << e;
  // A float image in millimetres with the scale: metres.
  EXPECT_FLOAT_EQ(ReadDepthImage(tiff, {}, mm).at<float>(1, 1), 0.7f);
  EXPECT_FLOAT_EQ(ReadDepthImage(tiff).at<float>(1, 1), 700.0f);  // float without one: metres as stored
}

TEST(DepthCheck, InvalidFractionAndMedian) {
  cv::Mat d(10, 10, CV_32FC1, cv::Scalar(0.8));
  d.rowRange(0, 3).setTo(0.0f);                                                // 30 holes
  d.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();                 // + 1
  d.at<float>(6, 6) = -1.0f;                                                   // + 1
  d.at<float>(7, 7) = std::numeric_limits<float>::infinity();                  // + 1
  d.at<float>(8, 8) = 3.0f;
  const DepthImageStats st = CheckDepthImage(d);
  EXPECT_EQ(st.pixels, 100);
  EXPECT_EQ(st.invalid, 33);
  EXPECT_DOUBLE_EQ(st.invalid_fraction, 0.33);
  ASSERT_TRUE(st.median_valid_m);
  EXPECT_NEAR(*st.median_valid_m, 0.8, 1e-6);
  EXPECT_EQ(CheckDepthPlausible(st, "d.tiff"), "");
  EXPECT_THROW(CheckDepthImage(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(CheckDepthImage(cv::Mat(2, 2, CV_16UC1, cv::Scalar(1))), std::invalid_argument);
}

TEST(DepthCheck, ImplausibleDepthsNameTheMedianAndTheScale) {
  DepthReadOptions options;
  options.scale_name = "--depth-scale";
  // All invalid.
  const DepthImageStats none = CheckDepthImage(cv::Mat(4, 5, CV_32FC1, cv::Scalar(0)));
  EXPECT_FALSE(none.median_valid_m);
  EXPECT_EQ(ErrorOf<DataError>([&] { CheckDepthPlausible(none, "z.png", options); }),
            "z.png: no valid depth (all 20 pixels are 0, negative or not finite)");
  // Millimetres read as metres.
  const DepthImageStats mm = CheckDepthImage(cv::Mat(4, 5, CV_32FC1, cv::Scalar(523)));
  EXPECT_EQ(ErrorOf<DataError>([&] { CheckDepthPlausible(mm, "d.png", options); }),
            "d.png: median depth 523 m at depth scale 1 (metres per unit): is --depth-scale right? 0.001 would make "
            "it 0.523 m (0.001 converts millimetres)");
  // Scaled twice.
  options.scale = 0.001;
  const DepthImageStats tiny = CheckDepthImage(cv::Mat(4, 5, CV_32FC1, cv::Scalar(0.0007)));
  const std::string e = ErrorOf<DataError>([&] { CheckDepthPlausible(tiny, "d.png", options); });
  EXPECT_NE(e.find("median depth 0.0007 m at depth scale 0.001"), std::string::npos) << e;
  EXPECT_NE(e.find("1 would make it 0.7 m"), std::string::npos) << e;
  // Mostly holes: a warning, not an error.
  cv::Mat holes(10, 10, CV_32FC1, cv::Scalar(0));
  holes.rowRange(0, 4).setTo(0.9f);
  EXPECT_EQ(CheckDepthPlausible(CheckDepthImage(holes), "h.png", options),
            "h.png: 60% of the 100 depth pixels are 0, negative or not finite; grasps there get no depth");
}

TEST(CornellId, FromName) {
  EXPECT_EQ(CornellIdFromName("pcd0165cpos.txt"), 165);
  EXPECT_EQ(CornellIdFromName("pcd01x5"), -1);
  EXPECT_EQ(CornellIdFromName("abc"), -1);
}

// The shared data (skipped when absent): the counts its README gives.
TEST(CornellShared, Folder01) {
  const fs::path root = fs::path(GRASPKIT_SHARED_DIR) / "data" / "cornell";
  if (!fs::exists(root / "01")) GTEST_SKIP() << "no Cornell data at " << root;
  const auto samples = ScanCornell(root);
  ASSERT_EQ(samples.size(), 100u);
  EXPECT_EQ(samples.front().name, "pcd0100");
  EXPECT_EQ(samples.back().name, "pcd0199");
  for (const auto& s : samples) {
    ASSERT_FALSE(s.depth.empty()) << s.name;
    ASSERT_FALSE(s.negative.empty()) << s.name;
  }
  const auto by_name = [&](const std::string& n) {
    return *std::find_if(samples.begin(), samples.end(), [&](const CornellSample& s) { return s.name == n; });
  };
  const CornellLabels l165 = LoadLabels(by_name("pcd0165"));
  EXPECT_EQ(l165.skipped_nan, 1);
  EXPECT_FALSE(l165.positive.empty());
  EXPECT_TRUE(LoadLabels(by_name("pcd0154")).negative.empty());
  const CornellSample s0 = samples.front();
  const cv::Mat rgb = ReadRgb(s0);
  EXPECT_EQ(rgb.size(), cv::Size(640, 480));
  const cv::Mat depth = ReadDepth(s0, rgb.size());
  const float z = depth.at<float>(240, 320);
  EXPECT_TRUE(std::isfinite(z));
  EXPECT_GT(z, 0.3f);
  EXPECT_LT(z, 2.0f);
}

TEST(CornellShared, Crops) {
  const fs::path root = fs::path(GRASPKIT_SHARED_DIR) / "data" / "cornell-crops";
  if (!fs::exists(root)) GTEST_SKIP() << "no Cornell crops at " << root;
  const auto samples = ScanCornell(root);
  EXPECT_EQ(samples.size(), 555u);
  EXPECT_TRUE(samples.front().depth.empty());
  EXPECT_EQ(ReadRgb(samples.front()).size(), cv::Size(224, 224));
  EXPECT_FALSE(LoadLabels(samples.front()).positive.empty());
}

}  // namespace
}  // namespace graspkit
