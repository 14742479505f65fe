// The fold-file readers (graspkit/nets/fold_file.h) on arbitrary bytes: ReadPerImage on the
// parsed text, and ReadFoldResult / ReadFoldScores / ReadProtocol on a per-process scratch file
// (they take a path). Accepted scores must have an iou in [0, 1].
#include <cmath>

#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "graspkit/config/json_config.h"
#include "graspkit/nets/fold_file.h"

namespace fs = std::filesystem;
namespace nets = graspkit::nets;

namespace {

void CheckScores(const std::vector<nets::ScoredImage>& scores) {
  for (const nets::ScoredImage& s : scores) {
    if (!(s.iou >= 0.0 && s.iou <= 1.0)) graspkit::fuzz::Fail("a per_image iou outside [0, 1] was accepted");
  }
  (void)nets::PerImageCsv({{0, scores}});
  (void)nets::PerImageJson(scores).dump();
}

const fs::path& WorkDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("graspkit-fuzz-folds-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  static const graspkit::fuzz::ScratchCleanup cleanup{dir};  // removed (empty) at exit.
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = graspkit::fuzz::AsText(data, size);
  try {
    const nlohmann::json j = graspkit::ParseJson(text, "fuzz/fold0.json");
    try {
      CheckScores(nets::ReadPerImage(j, "fuzz per_image"));
    }
    FUZZ_EXPECTED_ERRORS
    if (j.is_object() && j.contains("per_image")) {
      try {
        CheckScores(nets::ReadPerImage(j["per_image"], "fuzz/fold0.json: per_image"));
      }
      FUZZ_EXPECTED_ERRORS
    }
    try {
      (void)nets::JsonDifferences(j, nlohmann::json::object({{"folds", 5}}));
    }
    FUZZ_EXPECTED_ERRORS
  }
  FUZZ_EXPECTED_ERRORS

  // The path readers: the same bytes as foldK.json and as protocol.json of a work folder.
  const fs::path& work = WorkDir();
  const fs::path fold = nets::FoldResultPath(work, 0);
  const fs::path protocol = nets::ProtocolPath(work);
  graspkit::fuzz::WriteScratch(fold, data, size);
  graspkit::fuzz::WriteScratch(protocol, data, size);
  try {
    (void)nets::ReadFoldResult(fold).dump();
  }
  FUZZ_EXPECTED_ERRORS
  try {
    CheckScores(nets::ReadFoldScores(fold));
  }
  FUZZ_EXPECTED_ERRORS
  try {
    (void)nets::ReadProtocol(work).dump();
  }
  FUZZ_EXPECTED_ERRORS
  std::error_code ec;
  fs::remove(fold, ec);
  fs::remove(protocol, ec);
  return 0;
}
