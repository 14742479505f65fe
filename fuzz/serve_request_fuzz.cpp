// The service's request → PipelineInput conversion (graspkit/serve/request_convert.h) on arbitrary
// bytes: parsed as a DetectRequest, or, when the first byte is odd, the rest as an image header.
// A request the conversion accepts must hold a BGR image, and a depth of its size when any.
// Small image limits keep each run short; the checks are the server's, before any decoding.
#include "fuzz_util.h"
#include "graspkit/serve/image_header.h"
#include "graspkit/serve/request_convert.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string bytes = graspkit::fuzz::AsText(data + 1, size - 1);
  try {
    if (data[0] & 1) {
      const graspkit::serve::ImageHeader h = graspkit::serve::ReadImageHeader(bytes, "fuzz");
      if (h.width == 0 || h.height == 0) graspkit::fuzz::Fail("ReadImageHeader accepted an empty image");
      return 0;
    }
    graspkit::v1::DetectRequest request;
    if (!request.ParseFromString(bytes)) return 0;
    graspkit::serve::RequestLimits limits;
    limits.max_side_px = 256;
    limits.max_pixels = 256 * 256;
    const graspkit::serve::DetectCall call = graspkit::serve::DecodeDetectRequest(request, limits);
    const cv::Mat& bgr = call.input.bgr;
    if (bgr.empty() || bgr.type() != CV_8UC3) graspkit::fuzz::Fail("accepted a request without a BGR image");
    if (!call.input.depth.empty() && call.input.depth.size() != bgr.size()) {
      graspkit::fuzz::Fail("accepted a depth of another size than the colour image");
    }
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
