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

// A key as it may appear in a message: at most 40 characters, control characters escaped.
std::string KeyText(const std::string& key) {
  std::string out;
  for (unsigned char c : key.substr(0, 40)) {
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return key.size() > 40 ? out + "..." : out;
}

// What every key of a fold result must be: each known key has one type, and an unknown key (a
// misspelling, a file of another tool) is an error rather than ignored.
void CheckFoldResultFields(const nlohmann::json& r, const fs::path& file) {
  GRASPKIT_CHECK_DATA(r.is_object(), file.string(), ": not a fold result (expected a JSON object, got ", r.type_name(),
                      ")");
  for (const auto& [key, v] : r.items()) {
    std::string expected;
    bool ok = false;
    if (key == "fold" || key == "images") {
      expected = "a non-negative integer";
      ok = v.is_number_integer() && v.get<long long>() >= 0;
    } else if (key == "model_ms_per_image" || key == "ms_per_image" || key == "train_wall_s") {
      expected = "a finite number";
      ok = v.is_number() && std::isfinite(v.get<double>());
    } else if (key == "accuracy") {
      expected = "an object of numbers";
      ok = v.is_object();
      for (const auto& [j, a] : v.items()) ok = ok && a.is_number() && std::isfinite(a.get<double>());
    } else if (key == "per_folder") {
      expected = "an object";
      ok = v.is_object();
    } else if (key == "per_image") {
      expected = "a list";
      ok = v.is_array();
    } else if (key == "variant") {
      expected = "a string";
      ok = v.is_string();
    } else if (key == "angle_error_deg" || key == "mask_iou") {
      expected = "an object";
      ok = v.is_object();
    } else {
      throw DataError(file.string() + ": unknown key \"" + KeyText(key) +
                      "\" in a fold result (expected fold, images, accuracy, model_ms_per_image, ms_per_image, "
                      "train_wall_s, per_folder, per_image, variant, angle_error_deg, mask_iou)");
    }
    GRASPKIT_CHECK_DATA(ok, file.string(), ": key \"", key, "\" must be ", expected, ", got ",
                        v.is_primitive() && v.dump().size() <= 40 ? v.dump() : std::string(v.type_name()));
  }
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

bool FoldResultExists(const fs::path& file) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (st.type() == fs::file_type::not_found) return false;
  if (ec) throw DataError("cannot read " + file.string() + ": " + ec.message());
  GRASPKIT_CHECK_DATA(fs::is_regular_file(st), file.string(), ": not a regular file (a fold result is a JSON file)");
  return true;
}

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
    GRASPKIT_CHECK_DATA(ok, where, ": malformed per_image entry ", config::Summarize(s),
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
  CheckFoldResultFields(r, file);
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
  CheckFoldResultFields(result, file);
  if (!result.contains("per_image")) {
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
