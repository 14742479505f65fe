// The Cornell label parser (graspkit/data/cornell.h) on arbitrary text. Besides not crashing,
// every rectangle it returns must be finite (issue 14 row 8: corners at 1e308 gave a width of inf).
#include "fuzz_util.h"
#include "graspkit/data/cornell.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = graspkit::fuzz::AsText(data, size);
  try {
    const graspkit::RectangleFile file = graspkit::ParseCornellRectangles(text, "fuzz/pcd0100cpos.txt");
    for (const graspkit::Grasp& g : file.grasps) {
      if (!g.IsFinite()) graspkit::fuzz::Fail("ParseCornellRectangles returned a non-finite rectangle");
      if (g.w < 0 || g.h < 0) graspkit::fuzz::Fail("ParseCornellRectangles returned a negative size");
    }
    if (file.skipped_nan < 0) graspkit::fuzz::Fail("negative skipped_nan");
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
