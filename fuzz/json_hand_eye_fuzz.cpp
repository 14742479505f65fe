// HandEyeFromJson (graspkit/config/json_config.h) after ParseJson, on arbitrary text. An accepted
// X_BC must be a finite rigid transform.
#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "graspkit/config/json_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const nlohmann::json j = graspkit::ParseJson(graspkit::fuzz::AsText(data, size), "fuzz/X_BC.json");
    const Eigen::Isometry3d X_BC = graspkit::HandEyeFromJson(j);
    if (!X_BC.matrix().allFinite()) graspkit::fuzz::Fail("HandEyeFromJson accepted a non-finite transform");
    const Eigen::Matrix3d R = X_BC.linear();
    if (!(R.transpose() * R).isIdentity(1e-5)) graspkit::fuzz::Fail("HandEyeFromJson accepted a non-rotation");
    (void)graspkit::HandEyeToJson(X_BC).dump();
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
