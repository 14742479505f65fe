#include "graspkit/nets/train_log.h"

#include "graspkit/core/text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "graspkit/core/rectangle_metric.h"

namespace graspkit::nets {

namespace {

std::string AccuracyColumns(const EpochRecord& r) {
  std::string out;
  for (double j : kReportedJaccardThresholds) {
    const auto it = r.monitor_accuracy.find(JaccardThresholdLabel(j));
    char buf[32];
    std::snprintf(buf, sizeof buf, ",%s", it == r.monitor_accuracy.end() ? "" : std::to_string(it->second).c_str());
    out += buf;
  }
  return out;
}

}  // namespace

std::string TrainLogCsv(const std::vector<EpochRecord>& history, const std::string& monitor) {
  std::ostringstream os;
  os << "epoch,step,lr,loss,rpn_objectness,rpn_box,head_class,head_box,wall_s,monitor_set,monitor_images,"
        "acc_0.25,acc_0.30,acc_0.35,acc_0.40,segmentation,center\n";
  for (const EpochRecord& r : history) {
    os << r.epoch << "," << r.step << "," << r.lr << "," << r.loss.total << "," << r.loss.rpn_objectness << ","
       << r.loss.rpn_box << "," << r.loss.head_class << "," << r.loss.head_box << "," << r.wall_s << ","
       << monitor << "," << r.monitor_images << AccuracyColumns(r) << "," << r.loss.segmentation << ","
       << r.loss.center << "\n";
  }
  return os.str();
}

cv::Mat TrainPlot(const std::vector<EpochRecord>& history, const std::string& monitor) {
  const int W = 900, H = 380, pad = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = (W - 3 * pad) / 2, ph = H - 2 * pad;
  const int n = static_cast<int>(history.size());
  auto panel = [&](int x0, const std::string& title) {
    cv::rectangle(img, {x0, pad}, {x0 + pw, pad + ph}, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, title, {x0, pad - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, "epoch 1", {x0, pad + ph + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, std::to_string(std::max(1, n)), {x0 + pw - 20, pad + ph + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  auto xpos = [&](int x0, int i) { return x0 + (n <= 1 ? pw / 2 : i * pw / (n - 1)); };
  panel(pad, "loss (log): total, head class (red), RPN (blue)");
  panel(2 * pad + pw, "top-1 accuracy, J > 0.25, " + monitor + " images");
  double lo = 1e9, hi = -1e9;
  for (const auto& r : history) {
    for (double v : {r.loss.total, r.loss.head_class, r.loss.rpn_objectness + r.loss.rpn_box}) {
      if (v > 0 && std::isfinite(v)) {
        lo = std::min(lo, std::log10(v));
        hi = std::max(hi, std::log10(v));
      }
    }
  }
  if (hi <= lo) hi = lo + 1;
  auto curve = [&](auto value, const cv::Scalar& colour, int x0, double vlo, double vhi, bool log) {
    std::vector<cv::Point> pts;
    for (int i = 0; i < n; ++i) {
      double v = value(history[i]);
      if (v < 0 || !std::isfinite(v)) continue;
      if (log) v = std::log10(std::max(v, 1e-9));
      const double f = (v - vlo) / (vhi - vlo);
      pts.emplace_back(xpos(x0, i), pad + ph - static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * ph)));
    }
    if (pts.size() == 1) cv::circle(img, pts[0], 3, colour, -1);
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  };
  curve([](const EpochRecord& r) { return r.loss.total; }, cv::Scalar(0, 0, 0), pad, lo, hi, true);
  curve([](const EpochRecord& r) { return r.loss.head_class; }, cv::Scalar(0, 0, 220), pad, lo, hi, true);
  curve([](const EpochRecord& r) { return r.loss.rpn_objectness + r.loss.rpn_box; }, cv::Scalar(220, 0, 0), pad,
        lo, hi, true);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", std::pow(10.0, hi));
  cv::putText(img, buf, {4, pad + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "%.3g", std::pow(10.0, lo));
  cv::putText(img, buf, {4, pad + ph}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const int x1 = 2 * pad + pw;
  cv::putText(img, "1.0", {x1 - 28, pad + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "0.0", {x1 - 28, pad + ph}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  curve(
      [](const EpochRecord& r) {
        const auto it = r.monitor_accuracy.find("0.25");
        return it == r.monitor_accuracy.end() ? -1.0 : it->second;
      },
      cv::Scalar(0, 140, 0), x1, 0.0, 1.0, false);
  return img;
}

std::string FormatIterationLine(const IterationReport& r) {
  const int width = 24;
  const int filled = r.iterations_per_epoch ? width * r.iteration / r.iterations_per_epoch : 0;
  const std::string bar = std::string(filled, '#') + std::string(width - filled, '.');
  std::string out;
  Appendf(&out, "epoch %d/%d [%s] %d/%d  loss %.3f (rpn %.3f+%.3f, head %.3f+%.3f)  lr %.4g  %.2f s/it  %s  ETA %s",
          r.epoch, r.epochs, bar.c_str(), r.iteration, r.iterations_per_epoch, r.running.total,
          r.running.rpn_objectness, r.running.rpn_box, r.running.head_class, r.running.head_box, r.lr,
          r.seconds_per_iteration, FormatClock(r.elapsed_s).c_str(), FormatClock(r.eta_s).c_str());
  if (r.running.segmentation > 0 || r.running.center > 0) {
    Appendf(&out, "  stage 2 seg %.3f centre %.3f", r.running.segmentation, r.running.center);
  }
  return out;
}

std::string FormatEpochLine(const EpochRecord& r, const std::string& monitor_set) {
  std::string out;
  Appendf(&out, "epoch %d done: loss %.4f, lr %.4g, wall %s", r.epoch, r.loss.total, r.lr,
          FormatClock(r.wall_s).c_str());
  const auto it = r.monitor_accuracy.find("0.25");
  if (r.monitor_images > 0 && it != r.monitor_accuracy.end()) {
    Appendf(&out, ", %s accuracy (J>0.25) %.4f on %d images", monitor_set.c_str(), it->second, r.monitor_images);
  }
  return out;
}

nlohmann::json TrainResultJson(const TrainResult& r) {
  nlohmann::json last = nlohmann::json::object();
  if (!r.history.empty()) {
    const EpochRecord& e = r.history.back();
    last = {{"epoch", e.epoch}, {"loss", e.loss.total}, {"monitor_images", e.monitor_images},
            {"monitor_accuracy", e.monitor_accuracy}};
  }
  return {{"finished", r.finished}, {"epochs_completed", r.epochs_completed}, {"steps", r.steps},
          {"wall_s", r.wall_s}, {"last_epoch", last}};
}

std::string FormatTrainResult(const TrainResult& r, const std::string& checkpoint) {
  std::string out;
  Appendf(&out, "%s after %d epoch(s), %lld iterations, %s wall time; checkpoint %s\n",
          r.finished ? "finished" : "stopped (time limit; run again with --resume)", r.epochs_completed,
          static_cast<long long>(r.steps), FormatClock(r.wall_s).c_str(), checkpoint.c_str());
  return out;
}

}  // namespace graspkit::nets
