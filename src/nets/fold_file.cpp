#include "graspkit/nets/fold_file.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <system_error>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit::nets {

namespace fs = std::filesystem;

namespace {

nlohmann::json ReadJson(const fs::path& file) { return config::ParseJson(ReadFileToString(file), file.string()); }

// A CSV field, quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

std::vector<JsonDifference> JsonDifferences(const nlohmann::json& a, const nlohmann::json& b) {
  const nlohmann::json fa = a.flatten(), fb = b.flatten();
  std::set<std::string> keys;
  for (const auto& [k, v] : fa.items()) keys.insert(k);
  for (const auto& [k, v] : fb.items()) keys.insert(k);
  std::vector<JsonDifference> out;
  for (const std::string& k : keys) {
    JsonDifference d;
    d.key = !k.empty() && k.front() == '/' ? k.substr(1) : k;
    d.in_a = fa.contains(k);
    d.in_b = fb.contains(k);
    if (d.in_a) d.a = fa.at(k);
    if (d.in_b) d.b = fb.at(k);
    if (d.in_a != d.in_b || d.a != d.b) out.push_back(d);
  }
  return out;
}

fs::path ProtocolPath(const fs::path& work) { return work / "protocol.json"; }
fs::path FoldResultPath(const fs::path& work, int fold) { return work / ("fold" + std::to_string(fold) + ".json"); }
fs::path FoldCheckpointPath(const fs::path& work, int fold) { return work / ("fold" + std::to_string(fold) + ".pt"); }

nlohmann::json PerImageJson(const std::vector<ScoredImage>& scores) {
  nlohmann::json list = nlohmann::json::array();
  for (const ScoredImage& s : scores) {
    list.push_back({{"folder", s.folder}, {"name", s.name}, {"id", s.id}, {"iou", s.iou}});
  }
  return list;
}

std::vector<ScoredImage> ReadPerImage(const nlohmann::json& list, const std::string& where) {
  GRASPKIT_CHECK_DATA(list.is_array(), where, ": per_image is not a list");
  std::vector<ScoredImage> out;
  for (const nlohmann::json& s : list) {
    const bool ok = s.is_object() && s.contains("folder") && s.at("folder").is_string() && s.contains("name") &&
                    s.at("name").is_string() && s.contains("id") && s.at("id").is_number_integer() &&
                    s.contains("iou") && s.at("iou").is_number() && std::isfinite(s.at("iou").get<double>());
    GRASPKIT_CHECK_DATA(ok, where, ": malformed per_image entry ", s.dump(),
                        " (expected folder, name, id and a finite iou)");
    out.push_back({s.at("folder").get<std::string>(), s.at("name").get<std::string>(), s.at("id").get<int>(),
                   s.at("iou").get<double>()});
  }
  return out;
}

std::string PerImageCsv(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds) {
  std::string csv = "fold,folder,name,id,iou";
  for (double t : kReportedJaccardThresholds) csv += ",correct_" + JaccardThresholdLabel(t);
  csv += "\n";
  for (const auto& [fold, scores] : folds) {
    for (const ScoredImage& s : scores) {
      char iou[32];
      std::snprintf(iou, sizeof iou, "%.17g", s.iou);  // exact: the correct_* columns follow from it
      csv += std::to_string(fold) + "," + CsvField(s.folder) + "," + CsvField(s.name) + "," + std::to_string(s.id) +
             "," + iou;
      for (double t : kReportedJaccardThresholds) csv += IsCorrectAt(s.iou, t) ? ",1" : ",0";
      csv += "\n";
    }
  }
  return csv;
}

nlohmann::json ReadFoldResult(const fs::path& file) {
  const nlohmann::json r = ReadJson(file);
  bool ok = r.is_object() && r.contains("images") && r.at("images").is_number_integer() && r.contains("accuracy") &&
            r.at("accuracy").is_object();
  for (const char* key : {"model_ms_per_image", "ms_per_image", "train_wall_s"}) {
    ok = ok && r.contains(key) && r.at(key).is_number();
  }
  if (ok) {
    for (const auto& [j, a] : r.at("accuracy").items()) ok = ok && a.is_number();
  }
  GRASPKIT_CHECK_DATA(ok, file.string(),
                      ": not a fold result (expected images, accuracy, model_ms_per_image, ms_per_image, "
                      "train_wall_s)");
  return r;
}

void WriteFoldResult(const fs::path& file, const nlohmann::json& result) {
  WriteFileAtomic(file, result.dump(2) + "\n");
}

std::vector<ScoredImage> ReadFoldScores(const fs::path& file) {
  const nlohmann::json result = ReadJson(file);
  if (!result.is_object() || !result.contains("per_image")) {
    throw DataError(file.string() + " has no per-image scores (written before they were kept): run its graspkit "
                    "eval --folds command again with --rescore");
  }
  return ReadPerImage(result.at("per_image"), file.string());
}

nlohmann::json ReadProtocol(const fs::path& work) {
  std::error_code ec;
  if (!fs::is_directory(work, ec)) throw DataError(work.string() + " is not a folder");
  const fs::path file = ProtocolPath(work);
  if (!fs::is_regular_file(file, ec)) {
    throw DataError(work.string() + " has no protocol.json: not a work folder of graspkit eval --folds");
  }
  const nlohmann::json protocol = ReadJson(file);
  GRASPKIT_CHECK_DATA(protocol.is_object() && protocol.contains("folds") && protocol.at("folds").is_number_integer() &&
                          protocol.at("folds").get<int>() > 0,
                      file.string(), ": no \"folds\" count");
  return protocol;
}

void CheckFoldProtocol(const fs::path& work, const nlohmann::json& protocol) {
  const fs::path file = ProtocolPath(work);
  std::error_code ec;
  const bool present = fs::exists(file, ec);
  if (ec) throw DataError("cannot read " + file.string() + ": " + ec.message());
  if (!present) {
    // Fold results without a protocol cannot be checked: refuse them rather than adopt them.
    for (const auto& entry : fs::directory_iterator(work, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("fold", 0) == 0) {
        throw DataError("work folder " + work.string() + " holds " + name +
                        " but no protocol.json: its folds cannot be checked against this command; use another "
                        "--work");
      }
    }
    WriteFileAtomic(file, protocol.dump(2) + "\n");
    return;
  }
  const nlohmann::json stored = ReadJson(file);
  if (stored == protocol) return;
  const JsonDifference d = JsonDifferences(stored, protocol).front();
  throw DataError("work folder " + work.string() + " holds folds of another protocol (" + d.key + ": " + d.AText() +
                  " there, " + d.BText() + " now); use another --work or the same options");
}

}  // namespace graspkit::nets
