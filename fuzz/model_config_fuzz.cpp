// The model and training configurations from JSON (graspkit/nets/model_config.h, train_config.h) after ParseJson:
// `train --model-config` and `train --print-config` output ({"model": ..., "train": ...}). Each
// reader validates, so an accepted configuration must also pass Validate().
#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "graspkit/config/json_config.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"

namespace nets = graspkit::nets;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j;
  try {
    j = graspkit::ParseJson(graspkit::fuzz::AsText(data, size), "fuzz/model.json");
  }
  FUZZ_EXPECTED_ERRORS
  if (j.is_null()) return 0;
  const nlohmann::json* model = &j;
  const nlohmann::json* train = &j;
  const nlohmann::json* augment = &j;
  if (j.is_object() && j.contains("model")) model = &j["model"];
  if (j.is_object() && j.contains("train")) train = &j["train"];
  if (train->is_object() && train->contains("augment")) augment = &(*train)["augment"];
  try {
    const nets::ModelConfig m = nets::ModelConfigFromJson(*model, "fuzz model config");
    (void)nets::ToJson(m).dump();
    (void)nets::ArchitectureDifferences(m, nets::CpuModelConfig());
  }
  FUZZ_EXPECTED_ERRORS
  try {
    const nets::TrainConfig t = nets::TrainConfigFromJson(*train, "fuzz train config");
    t.Validate();
    (void)nets::ToJson(t).dump();
  }
  FUZZ_EXPECTED_ERRORS
  try {
    (void)nets::ToJson(nets::AugmentConfigFromJson(*augment, "fuzz augment config")).dump();
  }
  FUZZ_EXPECTED_ERRORS
  return 0;
}
