// The checkpoint reader (graspkit/nets/grasp_detector.h) on mutated bytes, written to a
// per-process scratch file (the readers take a path): ReadCheckpointConfig, then
// CreateGraspDetector and one detection on a small image when the file is accepted. A corrupt
// archive must give DataError ("corrupt checkpoint", issue 14 row 4), never a LibTorch error,
// a crash, or a detector that loaded garbage silently.
#include <opencv2/core.hpp>

#include "fuzz_util.h"
#include "graspkit/nets/grasp_detector.h"

namespace nets = graspkit::nets;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& file = graspkit::fuzz::ScratchFile(".pt");
  static const graspkit::fuzz::ScratchCleanup cleanup{file};
  graspkit::fuzz::WriteScratch(file, data, size);
  try {
    const nets::ModelConfig config = nets::ReadCheckpointConfig(file);
    config.Validate();
    nets::DetectorOptions options;
    options.threads = 1;
    const std::unique_ptr<nets::GraspDetector> detector = nets::CreateGraspDetector(file, options);
    if (!detector) graspkit::fuzz::Fail("CreateGraspDetector returned null without throwing");
    for (const graspkit::Grasp& g : detector->Detect(cv::Mat(32, 40, CV_8UC3, cv::Scalar(90, 120, 150)))) {
      if (!g.IsFinite()) graspkit::fuzz::Fail("a loaded checkpoint detected a non-finite grasp");
    }
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
