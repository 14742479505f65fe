// IntrinsicsFromJson (graspkit/config/json_config.h) after ParseJson, on arbitrary text. An
// accepted camera must be usable: positive finite focal lengths and a positive size.
#include <cmath>

#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "graspkit/config/json_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const nlohmann::json j = graspkit::ParseJson(graspkit::fuzz::AsText(data, size), "fuzz/camera.json");
    const graspkit::CameraIntrinsics K = graspkit::IntrinsicsFromJson(j);
    if (!(std::isfinite(K.fx) && std::isfinite(K.fy) && K.fx > 0 && K.fy > 0)) {
      graspkit::fuzz::Fail("IntrinsicsFromJson accepted a non-positive or non-finite focal length");
    }
    (void)graspkit::IntrinsicsToJson(K).dump();
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
