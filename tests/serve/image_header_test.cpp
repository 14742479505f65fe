// The headers the service judges a request by before decoding: sizes, depths and corruption.
#include <gtest/gtest.h>

#include "graspkit/serve/image_header.h"
#include "serve/serve_test_util.h"

namespace graspkit::test {
namespace {

using serve::ImageHeader;
using serve::ReadImageHeader;

TEST(ImageHeader, ReadsPngAndJpegSizesWithoutDecoding) {
  const ImageHeader png = ReadImageHeader(EncodePng(cv::Mat(48, 64, CV_16UC1, cv::Scalar(7))), "d");
  EXPECT_EQ(png.format, ImageHeader::Format::kPng);
  EXPECT_EQ(png.width, 64u);
  EXPECT_EQ(png.height, 48u);
  EXPECT_EQ(png.bit_depth, 16);
  EXPECT_EQ(png.png_colour_type, 0);
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", cv::Mat(30, 50, CV_8UC3, cv::Scalar(1, 2, 3)), jpeg);
  const ImageHeader j = ReadImageHeader(std::string(jpeg.begin(), jpeg.end()), "rgb");
  EXPECT_EQ(j.format, ImageHeader::Format::kJpeg);
  EXPECT_EQ(j.width, 50u);
  EXPECT_EQ(j.height, 30u);
  EXPECT_EQ(j.channels, 3);
  const ImageHeader bomb = ReadImageHeader(PngClaiming(100000, 100000), "rgb");
  EXPECT_EQ(bomb.width, 100000u);  // read, not decoded: the size limit is the caller's
}

TEST(ImageHeader, RefusesWhatIsNotAWholeImageNamingTheField) {
  const auto message = [](const std::string& bytes) {
    try {
      ReadImageHeader(bytes, "rgb.encoded");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string png = PngClaiming(64, 48);
  EXPECT_EQ(message(""), "rgb.encoded: no image bytes");
  EXPECT_NE(message("BM\x01\x02").find("neither PNG nor JPEG"), std::string::npos);
  for (size_t cut : {10u, 20u, 40u, 60u}) EXPECT_EQ(message(png.substr(0, cut)).rfind("rgb.encoded: ", 0), 0u) << cut;
  EXPECT_NE(message(PngClaiming(0, 48)).find("0x48"), std::string::npos);
  EXPECT_NE(message(PngClaiming(64, 48, 3, 2)).find("bit depth 3"), std::string::npos);
  EXPECT_NE(message(PngClaiming(64, 48, 8, 5)).find("colour type 5"), std::string::npos);
  EXPECT_NE(message(std::string("\xFF\xD8\xFF\xD9", 4)).find("JPEG"), std::string::npos);
  std::string crc = png;
  crc[crc.size() - 20] ^= 0x40;  // inside IDAT
  EXPECT_NE(message(crc).find("bad CRC"), std::string::npos);
}

}  // namespace
}  // namespace graspkit::test
