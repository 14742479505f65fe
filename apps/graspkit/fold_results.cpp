// What `eval --folds` keeps of a fold and `compare` reads back: per-image scores, protocol
// differences.
#include <cmath>
#include <cstdio>
#include <set>

#include "commands.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit::cli {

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

namespace {
// A CSV field, quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}
}  // namespace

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

}  // namespace graspkit::cli
