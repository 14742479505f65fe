#include "graspkit/nets/miss_table.h"

#include "graspkit/core/error.h"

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

}  // namespace graspkit::nets
