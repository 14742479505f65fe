// The grasp readers (graspkit/config/json_config.h) after ParseJson, on arbitrary text: a grasp
// list (`draw` with a JSON label), a prediction file ({"pcd0100": [grasps], ...}, `score --pred`,
// read with GraspListFromJson per sample as the CLI does) and a single grasp.
#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "graspkit/config/json_config.h"

namespace {

void CheckAll(const std::vector<graspkit::Grasp>& grasps) {
  for (const graspkit::Grasp& g : grasps) {
    if (!g.IsFinite()) graspkit::fuzz::Fail("a grasp reader accepted a non-finite grasp");
    (void)graspkit::GraspToJson(g).dump();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;
  try {
    j = graspkit::ParseJson(graspkit::fuzz::AsText(data, size), "fuzz/pred.json");
  }
  FUZZ_EXPECTED_ERRORS
  if (j.is_discarded() || j.is_null()) return 0;
  try {
    CheckAll(graspkit::GraspListFromJson(j, "fuzz/labels.json"));
  }
  FUZZ_EXPECTED_ERRORS
  try {
    CheckAll({graspkit::GraspFromJson(j, "fuzz/grasp")});
  }
  FUZZ_EXPECTED_ERRORS
  if (j.is_object()) {
    try {
      for (const auto& item : j.items()) CheckAll(graspkit::GraspListFromJson(item.value(), "fuzz/pred.json: " + item.key()));
    }
    FUZZ_EXPECTED_ERRORS
  }
  return 0;
}
