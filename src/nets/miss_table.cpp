#include "graspkit/nets/miss_table.h"

#include <algorithm>
#include <map>
#include <cstdio>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/text.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/vision/contact_sheet.h"
#include "graspkit/vision/image_io.h"

namespace graspkit::nets {

namespace fs = std::filesystem;

namespace {

MissCounts Zeros() {
  MissCounts c;
  for (MissClass m : kMissClasses) c[m] = 0;
  return c;
}

void Add(MissTable& t, const std::vector<ScoredImage>& images, const std::string& where) {
  for (const ScoredImage& s : images) {
    if (!s.miss) {
      throw DataError(
          where + ": per_image entry " + s.name +
          " has no miss class (scored before they were kept): run its graspkit eval --folds command "
          "again with --rescore");
    }
    ++t.images;
    ++t.all[*s.miss];
    if (!t.per_folder.count(s.folder)) t.per_folder[s.folder] = Zeros();
    ++t.per_folder[s.folder][*s.miss];
    ++t.folder_images[s.folder];
  }
}

}  // namespace

nlohmann::json MissCountsToJson(const MissCounts& counts) {
  nlohmann::json j = nlohmann::json::object();
  for (MissClass c : kMissClasses) {
    const auto it = counts.find(c);
    j[ToString(c)] = it == counts.end() ? 0 : it->second;
  }
  return j;
}

MissTable TabulateMisses(const std::vector<ScoredImage>& images, const std::string& where) {
  MissTable t;
  t.all = Zeros();
  Add(t, images, where);
  return t;
}

std::vector<RankedMiss> WorstMisses(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds,
                                    int count, const std::string& where) {
  GRASPKIT_CHECK_ARG(count >= 0, "WorstMisses: count must be >= 0, got ", count);
  std::vector<RankedMiss> misses;
  for (const auto& [fold, scores] : folds) {
    for (const ScoredImage& s : scores) {
      if (!s.miss) {
        throw DataError(where + ": image " + s.name + " of fold " + std::to_string(fold) +
                        " has no miss class (its fold file was scored before they were kept): add --rescore");
      }
      if (*s.miss != MissClass::kHit && s.ground_truth) misses.push_back({fold, &s});
    }
  }
  const auto found_in_top5 = [](const RankedMiss& m) {
    return IsCorrectAt(m.image->top_k_iou ? m.image->top_k_iou->back() : 0.0, 0.25);
  };
  std::stable_sort(misses.begin(), misses.end(), [&](const RankedMiss& a, const RankedMiss& b) {
    const bool fa = found_in_top5(a), fb = found_in_top5(b);
    if (fa != fb) return !fa;
    return a.image->iou < b.image->iou;
  });
  if (static_cast<int>(misses.size()) > count) misses.resize(count);
  return misses;
}

MissTable PoolMissClasses(const std::vector<fs::path>& works) {
  MissTable t;
  t.all = Zeros();
  for (const fs::path& work : works) {
    const int folds = ReadProtocol(work).at("folds").get<int>();
    int found = 0;
    for (int f = 0; f < folds; ++f) {
      const fs::path file = FoldResultPath(work, f);
      if (!FoldResultExists(file)) continue;
      Add(t, ReadFoldScores(file), file.string());
      t.fold_files.push_back(file);
      ++found;
    }
    GRASPKIT_CHECK_DATA(found > 0, work.string(), " has no finished fold (foldK.json)");
  }
  return t;
}

cv::Mat MissContactSheet(const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds,
                         const std::vector<LabeledImage>& images, int count, const std::string& where) {
  const std::vector<RankedMiss> worst = WorstMisses(folds, count, where);
  std::map<std::pair<std::string, std::string>, const LabeledImage*> by_name;
  for (const LabeledImage& im : images) by_name[{im.group, im.name}] = &im;
  std::vector<ContactTile> tiles;
  for (const RankedMiss& m : worst) {
    const ScoredImage& s = *m.image;
    const auto it = by_name.find({s.folder, s.name});
    if (it == by_name.end()) continue;
    char line[3][96];
    std::snprintf(line[0], sizeof line[0], "%s %s%s", s.name.c_str(), s.folder.c_str(),
                  m.fold >= 0 ? (" f" + std::to_string(m.fold)).c_str() : "");
    std::snprintf(line[1], sizeof line[1], "%s  IoU %.2f", ToString(*s.miss).c_str(), s.iou);
    if (s.top1) {
      const double dtheta = RadToDeg(GraspAngleDistance(s.top1->theta, s.ground_truth->theta));
      std::snprintf(line[2], sizeof line[2], "top-5 IoU %.2f  dth %.0f deg", s.top_k_iou ? s.top_k_iou->back() : 0.0,
                    dtheta);
    } else {
      std::snprintf(line[2], sizeof line[2], "no grasp");
    }
    tiles.push_back({PixelsOf(*it->second), *s.ground_truth, s.top1, {line[0], line[1], line[2]}});
  }
  return tiles.empty() ? cv::Mat() : DrawContactSheet(tiles);
}

nlohmann::json WriteMissFiles(const std::filesystem::path& dir,
                              const std::vector<std::pair<int, std::vector<ScoredImage>>>& folds,
                              const std::vector<LabeledImage>& images, int count) {
  const cv::Mat sheet = MissContactSheet(folds, images, count, "--misses");
  WriteFileAtomic(dir / "misses.csv", MissCsv(folds));
  if (!sheet.empty()) WriteImageAtomic(dir / "misses.png", sheet);
  std::vector<ScoredImage> all;
  for (const auto& [fold, scores] : folds) all.insert(all.end(), scores.begin(), scores.end());
  return MissCountsToJson(TabulateMisses(all, "--misses").all);
}

nlohmann::json MissTableJson(const MissTable& t) {
  nlohmann::json per_folder = nlohmann::json::object(), files = nlohmann::json::array();
  for (const auto& [folder, counts] : t.per_folder) {
    per_folder[folder] = {{"images", t.folder_images.at(folder)}, {"classes", MissCountsToJson(counts)}};
  }
  for (const auto& f : t.fold_files) files.push_back(f.string());
  return {{"images", t.images}, {"classes", MissCountsToJson(t.all)}, {"per_folder", per_folder}, {"fold_files", files}};
}

std::string FormatMissTable(const MissTable& t) {
  std::string out;
  Appendf(&out, "%zu fold files, %d images; count (share of the column's images)\n\n", t.fold_files.size(), t.images);
  Appendf(&out, "%-12s %14s", "class", "all");
  for (const auto& [folder, counts] : t.per_folder) Appendf(&out, " %18s", folder.c_str());
  out += "\n";
  const auto cell = [](int n, int total) {
    std::string c;
    Appendf(&c, "%d (%.1f%%)", n, total > 0 ? 100.0 * n / total : 0.0);
    return c;
  };
  for (MissClass c : kMissClasses) {
    Appendf(&out, "%-12s %14s", ToString(c).c_str(), cell(t.all.at(c), t.images).c_str());
    for (const auto& [folder, counts] : t.per_folder) {
      Appendf(&out, " %18s", cell(counts.at(c), t.folder_images.at(folder)).c_str());
    }
    out += "\n";
  }
  Appendf(&out, "%-12s %14d", "images", t.images);
  for (const auto& [folder, counts] : t.per_folder) Appendf(&out, " %18d", t.folder_images.at(folder));
  out += "\n";
  return out;
}

}  // namespace graspkit::nets
