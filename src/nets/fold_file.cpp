#include "graspkit/nets/fold_file.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <system_error>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"

namespace graspkit::nets {

namespace fs = std::filesystem;

namespace {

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
    } else if (key == "angle_error_deg" || key == "mask_iou" || key == "object_boxes") {
      expected = "an object";
      ok = v.is_object();
    } else if (key == "top_k") {
      expected = "an object of accuracy objects";
      ok = v.is_object();
      for (const auto& [k, table] : v.items()) {
        ok = ok && table.is_object();
        for (const auto& [j, a] : table.items()) ok = ok && a.is_number() && std::isfinite(a.get<double>());
      }
    } else {
      throw DataError(file.string() + ": unknown key \"" + KeyText(key) +
                      "\" in a fold result (expected fold, images, accuracy, model_ms_per_image, ms_per_image, "
                      "train_wall_s, per_folder, per_image, variant, angle_error_deg, mask_iou, object_boxes, top_k)");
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

namespace {

nlohmann::json GraspJson(const Grasp& g) {
  return {{"x", g.x}, {"y", g.y}, {"w", g.w}, {"h", g.h}, {"theta_deg", RadToDeg(g.theta)}};
}

// A "top1" / "gt" object; nullopt (with `ok` false) when malformed.
std::optional<Grasp> ReadGrasp(const nlohmann::json& j, bool& ok) {
  Grasp g;
  double* fields[] = {&g.x, &g.y, &g.w, &g.h, &g.theta};
  const char* keys[] = {"x", "y", "w", "h", "theta_deg"};
  ok = j.is_object() && j.size() == 5;
  for (int i = 0; ok && i < 5; ++i) {
    ok = j.contains(keys[i]) && j.at(keys[i]).is_number() && std::isfinite(j.at(keys[i]).get<double>());
    if (ok) *fields[i] = j.at(keys[i]).get<double>();
  }
  if (!ok) return std::nullopt;
  g.theta = DegToRad(g.theta);
  return g;
}

std::string TopKLabel(int k) { return std::to_string(k); }

}  // namespace

nlohmann::json PerImageJson(const std::vector<ScoredImage>& scores) {
  nlohmann::json list = nlohmann::json::array();
  for (const ScoredImage& s : scores) {
    nlohmann::json e = {{"folder", s.folder}, {"name", s.name}, {"id", s.id}, {"iou", s.iou}};
    if (s.miss) e["miss"] = ToString(*s.miss);
    if (s.top1) e["top1"] = GraspJson(*s.top1);
    if (s.ground_truth) e["gt"] = GraspJson(*s.ground_truth);
    if (s.top_k_iou) {
      nlohmann::json t = nlohmann::json::object();
      for (size_t k = 0; k < kReportedTopK.size(); ++k) t[TopKLabel(kReportedTopK[k])] = (*s.top_k_iou)[k];
      e["top_k_iou"] = t;
    }
    list.push_back(e);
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
    ScoredImage r{s.at("folder").get<std::string>(), s.at("name").get<std::string>(), s.at("id").get<int>(),
                  s.at("iou").get<double>()};
    if (s.contains("miss")) {
      const nlohmann::json& m = s.at("miss");
      GRASPKIT_CHECK_DATA(m.is_string(), where, ": per_image entry ", r.name, ": \"miss\" must be a string, got ",
                          config::Summarize(m));
      try {
        r.miss = ParseMissClass(m.get<std::string>());
      } catch (const std::invalid_argument& e) {
        throw DataError(where + ": per_image entry " + r.name + ": " + e.what());
      }
    }
    for (const char* key : {"top1", "gt"}) {
      if (!s.contains(key)) continue;
      bool grasp_ok = false;
      const std::optional<Grasp> g = ReadGrasp(s.at(key), grasp_ok);
      GRASPKIT_CHECK_DATA(grasp_ok, where, ": per_image entry ", r.name, ": \"", key, "\" must be {x, y, w, h, "
                          "theta_deg} of finite numbers, got ", config::Summarize(s.at(key)));
      (std::string(key) == "top1" ? r.top1 : r.ground_truth) = g;
    }
    if (s.contains("top_k_iou")) {
      const nlohmann::json& t = s.at("top_k_iou");
      std::array<double, kReportedTopK.size()> iou{};
      bool top_ok = t.is_object() && t.size() == kReportedTopK.size();
      for (size_t k = 0; top_ok && k < kReportedTopK.size(); ++k) {
        const std::string label = TopKLabel(kReportedTopK[k]);
        top_ok = t.contains(label) && t.at(label).is_number() && std::isfinite(t.at(label).get<double>());
        if (top_ok) iou[k] = t.at(label).get<double>();
      }
      GRASPKIT_CHECK_DATA(top_ok, where, ": per_image entry ", r.name,
                          ": \"top_k_iou\" must be {\"1\", \"3\", \"5\"} of finite numbers, got ",
                          config::Summarize(t));
      r.top_k_iou = iou;
    }
    out.push_back(std::move(r));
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

std::string MissCsv(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds) {
  std::string csv = "fold,folder,name,id,iou,miss";
  for (const char* g : {"top1", "gt"}) {
    for (const char* f : {"x", "y", "w", "h", "theta_deg"}) csv += std::string(",") + g + "_" + f;
  }
  for (int k : kReportedTopK) csv += ",top" + std::to_string(k) + "_iou";
  csv += "\n";
  const auto number = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  for (const auto& [fold, scores] : folds) {
    for (const ScoredImage& s : scores) {
      char iou[32];
      std::snprintf(iou, sizeof iou, "%.17g", s.iou);
      csv += std::to_string(fold) + "," + CsvField(s.folder) + "," + CsvField(s.name) + "," + std::to_string(s.id) +
             "," + iou + "," + (s.miss ? ToString(*s.miss) : std::string());
      for (const std::optional<Grasp>* g : {&s.top1, &s.ground_truth}) {
        if (*g) {
          for (double v : {(*g)->x, (*g)->y, (*g)->w, (*g)->h, RadToDeg((*g)->theta)}) csv += "," + number(v);
        } else {
          csv += ",,,,,";
        }
      }
      for (size_t k = 0; k < kReportedTopK.size(); ++k) csv += "," + (s.top_k_iou ? number((*s.top_k_iou)[k]) : "");
      csv += "\n";
    }
  }
  return csv;
}

nlohmann::json ReadFoldResult(const fs::path& file) {
  const nlohmann::json r = config::ReadJsonFile(file);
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

nlohmann::json WithoutGroundTruth(nlohmann::json fold_result) {
  if (fold_result.is_object() && fold_result.contains("per_image") &&
      fold_result.at("per_image").is_array()) {
    for (nlohmann::json& entry : fold_result.at("per_image")) {
      if (entry.is_object()) entry.erase("gt");
    }
  }
  return fold_result;
}

void WriteFoldResult(const fs::path& file, const nlohmann::json& result) {
  WriteFileAtomic(file, result.dump(2) + "\n");
}

std::vector<ScoredImage> ReadFoldScores(const fs::path& file) {
  const nlohmann::json result = config::ReadJsonFile(file);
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
  const nlohmann::json protocol = config::ReadJsonFile(file);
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
  nlohmann::json stored = config::ReadJsonFile(file);
  if (stored.is_object() && stored.contains("model")) EraseAbsentDefaultsOfModel(stored["model"]);
  if (stored.is_object() && stored.contains("train")) EraseAbsentDefaultsOfTrain(stored["train"]);
  if (stored == protocol) return;
  const JsonDifference d = JsonDifferences(stored, protocol).front();
  throw DataError("work folder " + work.string() + " holds folds of another protocol (" + d.key + ": " + d.AText() +
                  " there, " + d.BText() + " now); use another --work or the same options");
}

int ExportFoldsWithoutGroundTruth(const std::filesystem::path& work, const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  const int folds = ReadProtocol(work).at("folds").get<int>();
  std::error_code ec;
  if (fs::exists(out, ec) && fs::equivalent(out, work, ec)) {
    throw DataError("-o: " + out.string() + " is the work folder itself: export into another folder");
  }
  if (fs::is_directory(out, ec) && !fs::is_empty(out, ec)) {
    throw DataError("-o: " + out.string() + " is not empty: export into a new or empty folder");
  }
  const std::string protocol = ReadFileToString(ProtocolPath(work));
  std::vector<std::pair<int, nlohmann::json>> results;
  for (int f = 0; f < folds; ++f) {
    const fs::path file = FoldResultPath(work, f);
    if (!FoldResultExists(file)) continue;
    nlohmann::json result = ReadFoldResult(file);
    if (result.contains("per_image")) ReadPerImage(result.at("per_image"), file.string());
    results.emplace_back(f, WithoutGroundTruth(std::move(result)));
  }
  if (results.empty()) throw DataError(work.string() + " has no finished fold (foldK.json) to export");
  PrepareOutputFolder("-o", out);
  WriteFileAtomic(ProtocolPath(out), protocol);
  for (const auto& [f, result] : results) WriteFoldResult(FoldResultPath(out, f), result);
  return static_cast<int>(results.size());
}

}  // namespace graspkit::nets
