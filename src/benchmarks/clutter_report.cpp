// What a clutter-removal run reports (clutter.h): the summary per planner with Wilson intervals,
// the failed grasps and why, the JSON, and the contact sheet of the failures.
#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/benchmarks/clutter.h"
#include "graspkit/benchmarks/results_json.h"
#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/vision/draw.h"

namespace graspkit::sim {
namespace {

nlohmann::json Interval(const ProportionInterval& i, double scale) { return {scale * i.low, scale * i.high}; }

}  // namespace

ProportionInterval WilsonInterval(int k, int n, double z) {
  GRASPKIT_CHECK_ARG(n >= 0 && k >= 0 && k <= n, "a proportion needs 0 <= successes <= trials, got ", k, " of ", n);
  if (n == 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

ClutterSummary ClutterResult::Summarize(const std::string& variant) const {
  ClutterSummary s;
  for (const ClutterRound& r : rounds) {
    if (r.variant != variant) continue;
    ++s.rounds;
    s.grasps += r.grasps;
    s.successes += r.successes;
    s.objects += static_cast<int>(r.objects.size());
    s.removed += r.removed;
    for (const ClutterStepRecord& st : r.steps) {
      s.planning_ms_total += st.planning_ms;
      ++s.planning_calls;
      if (st.executed && st.failure != ClutterFailure::kNone) ++s.failures[st.failure];
    }
  }
  return s;
}

std::string FormatClutterReport(const ClutterParams& p, const ClutterResult& r) {
  std::string out;
  Appendf(&out, "graspkit sim clutter: %s scenes, %d objects each, %d round(s) (seed %u), step limit %d, %s%s\n",
          ToString(p.scene_type), p.objects_per_scene, p.rounds, p.seed, p.step_limit(), DescribeCell(p.scene).c_str(),
          p.depth_noise ? ", structured-light depth noise" : "");
  Appendf(&out, "%-8s %6s %18s %18s %9s %9s   %s\n", "variant", "grasps", "success [95% CI]", "cleared [95% CI]",
          "ms/grasp", "objects", "failed: why / rounds ended");
  for (const std::string& v : r.variants) {
    const ClutterSummary s = r.Summarize(v);
    std::map<std::string, int> ends;
    for (const ClutterRound& rr : r.rounds) {
      if (rr.variant == v) ++ends[ToString(rr.stop)];
    }
    std::string why;
    for (const auto& [f, n] : s.failures) Appendf(&why, "%s%s %d", why.empty() ? "" : ", ", ToString(f), n);
    std::string ended;
    for (const auto& [e, n] : ends) Appendf(&ended, "%s%s %d", ended.empty() ? "" : ", ", e.c_str(), n);
    const ProportionInterval si = WilsonInterval(s.successes, s.grasps), ci = WilsonInterval(s.removed, s.objects);
    Appendf(&out, "%-8s %6d %5.1f%% [%4.1f, %5.1f] %5.1f%% [%4.1f, %5.1f] %9.1f %4d/%-4d   %s / %s\n", v.c_str(),
            s.grasps, 100 * s.success_rate(), 100 * si.low, 100 * si.high, s.percent_cleared(), 100 * ci.low,
            100 * ci.high, s.ms_per_grasp(), s.removed, s.objects, why.empty() ? "none" : why.c_str(), ended.c_str());
  }
  for (const SkippedObject& k : p.scene.object_set.skipped)
    Appendf(&out, "skipped object %s: %s\n", k.folder.c_str(), k.reason.c_str());
  Appendf(&out,
          "(success: grasps that lifted an object; cleared: objects removed of those placed; Wilson 95 %% intervals; "
          "wall %.1f s)\n",
          r.wall_time_s);
  return out;
}

nlohmann::json ClutterJson(const ClutterParams& p, const ClutterResult& r) {
  nlohmann::json variants = nlohmann::json::object(), rounds = nlohmann::json::array();
  for (const std::string& v : r.variants) {
    const ClutterSummary s = r.Summarize(v);
    nlohmann::json counts = nlohmann::json::object(), failures = nlohmann::json::array();
    for (const auto& [f, n] : s.failures) counts[ToString(f)] = n;
    for (const ClutterRound& rr : r.rounds) {
      if (rr.variant != v) continue;
      for (const ClutterStepRecord& st : rr.steps) {
        if (!st.executed || st.failure == ClutterFailure::kNone) continue;
        failures.push_back({{"round", rr.round},
                            {"step", st.step},
                            {"object", st.target.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.target)},
                            {"reason", ToString(st.failure)},
                            {"message", st.message}});
      }
    }
    variants[v] = {{"grasps", s.grasps},
                   {"successes", s.successes},
                   {"success_rate", s.success_rate()},
                   {"success_rate_ci95", Interval(WilsonInterval(s.successes, s.grasps), 1.0)},
                   {"percent_cleared", s.percent_cleared()},
                   {"percent_cleared_ci95", Interval(WilsonInterval(s.removed, s.objects), 100.0)},
                   {"ms_per_grasp", s.ms_per_grasp()},
                   {"objects", s.objects},
                   {"removed", s.removed},
                   {"failure_counts", counts},
                   {"failures", failures}};
  }
  for (const ClutterRound& rr : r.rounds) {
    nlohmann::json steps = nlohmann::json::array();
    for (const ClutterStepRecord& st : rr.steps) {
      steps.push_back({{"step", st.step},
                       {"executed", st.executed},
                       {"target", st.target.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.target)},
                       {"lifted", st.lifted},
                       {"fell_off", st.fell_off},
                       {"outcome", st.executed ? nlohmann::json(ToString(st.outcome)) : nlohmann::json(nullptr)},
                       {"failure", st.executed ? nlohmann::json(ToString(st.failure)) : nlohmann::json(nullptr)},
                       {"message", st.message},
                       {"planning_ms", st.planning_ms},
                       {"peak_abs_mz_nm", st.peak_abs_mz_nm}});
    }
    rounds.push_back({{"variant", rr.variant},
                      {"round", rr.round},
                      {"objects", rr.objects},
                      {"grasps", rr.grasps},
                      {"successes", rr.successes},
                      {"removed", rr.removed},
                      {"stop", ToString(rr.stop)},
                      {"steps", steps}});
  }
  nlohmann::json j = {{"scenes", ToString(p.scene_type)},
                      {"rounds", p.rounds},
                      {"objects_per_scene", p.objects_per_scene},
                      {"seed", p.seed},
                      {"max_steps", p.step_limit()},
                      {"depth_noise", p.depth_noise.has_value()},
                      {"vary_looks", p.vary_looks},
                      {"object_set", p.scene.object_set.dir.string()},
                      {"skipped", SkippedJson(p.scene.object_set.skipped)},
                      {"variants", variants},
                      {"per_round", rounds},
                      {"wall_time_s", r.wall_time_s}};
  // Only when on, so that a run without it reads as before.
  if (p.jaw_check) j["jaw_check"] = true;
  return j;
}

cv::Mat ClutterFailureSheet(const ClutterResult& r, int columns) {
  GRASPKIT_CHECK_ARG(columns >= 1 && columns <= 16, "a contact sheet needs 1 to 16 columns, got ", columns);
  std::vector<cv::Mat> tiles;
  for (const ClutterRound& rr : r.rounds) {
    for (const ClutterStepRecord& st : rr.steps) {
      if (!st.frame) continue;
      cv::Mat bgr = BgrImageOf(*st.frame);
      DrawGrasps(bgr, {st.grasp});
      cv::Mat tile;
      cv::resize(bgr, tile, cv::Size(bgr.cols / 2, bgr.rows / 2), 0, 0, cv::INTER_AREA);
      std::string caption;
      Appendf(&caption, "%s r%d s%d %s: %s", rr.variant.c_str(), rr.round, st.step,
              st.target.empty() ? "(background)" : st.target.c_str(), ToString(st.failure));
      cv::rectangle(tile, cv::Rect(0, 0, tile.cols, 18), cv::Scalar(0, 0, 0), cv::FILLED);
      cv::putText(tile, caption, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
      tiles.push_back(tile);
    }
  }
  if (tiles.empty()) {
    cv::Mat none(240, 320, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(none, "no failed grasp", cv::Point(80, 124), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    return none;
  }
  const int cols = std::min(columns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  const int tw = tiles[0].cols, th = tiles[0].rows;
  cv::Mat sheet(rows * th, cols * tw, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int c = static_cast<int>(i) % cols, rr = static_cast<int>(i) / cols;
    tiles[i].copyTo(sheet(cv::Rect(c * tw, rr * th, tw, th)));
  }
  return sheet;
}

}  // namespace graspkit::sim
