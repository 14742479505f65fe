#include "graspkit/benchmarks/simulated_demo.h"

#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/benchmarks/clutter_pipeline.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/vision/gnuplot.h"
#include "graspkit/vision/image_io.h"

namespace graspkit::sim {
namespace {

namespace fs = std::filesystem;

ClutterParams TableOf(const SimulatedDemoParams& p) {
  ClutterParams c;
  c.scene = p.scene;
  c.objects = ClutterObjectNames(p.scene.gripper.max_opening_m);
  c.objects_per_scene = p.objects;
  c.rounds = 1;
  c.seed = p.seed;
  return c;
}

// The pipeline's object `o` against the rendered segmentation: its own scene object (most of its
// pixels), the one under its grasp, and the others its box covers.
DemoObject CheckObject(const ObjectGrasp& o, const cv::Mat& objects, const cv::Mat& scene_labels, const Scene& scene) {
  DemoObject d;
  d.grasp = o;
  const int n = scene.num_objects();
  auto name = [&](int k) { return k >= 0 && k < n ? std::optional<std::string>(scene.object_name(k)) : std::nullopt; };
  std::vector<long> under_mask(n, 0), pixels(n, 0);
  for (int r = 0; r < scene_labels.rows; ++r) {
    const std::uint8_t* s = scene_labels.ptr<std::uint8_t>(r);
    const int* l = objects.empty() ? nullptr : objects.ptr<int>(r);
    for (int c = 0; c < scene_labels.cols; ++c) {
      const int k = s[c] - 1;
      if (k < 0 || k >= n) continue;
      ++pixels[k];
      if (l && o.label > 0 && l[c] == o.label) ++under_mask[k];
    }
  }
  int own = -1;
  for (int k = 0; k < n; ++k) {
    if (under_mask[k] > 0 && (own < 0 || under_mask[k] > under_mask[own])) own = k;
  }
  d.own = name(own);
  if (o.grasp) {
    const long u = std::lround(o.grasp->x), v = std::lround(o.grasp->y);
    if (u >= 0 && v >= 0 && u < scene_labels.cols && v < scene_labels.rows) {
      const int k = scene_labels.at<std::uint8_t>(static_cast<int>(v), static_cast<int>(u)) - 1;
      d.under_grasp = name(k);
      d.grasp_on_own = own >= 0 && k == own;
    }
  }
  if (o.box) {
    cv::Mat box_mask = cv::Mat::zeros(scene_labels.size(), CV_8UC1);
    std::vector<cv::Point> corners;
    for (const Eigen::Vector2d& p : o.box->ToCorners()) corners.emplace_back(std::lround(p.x()), std::lround(p.y()));
    cv::fillConvexPoly(box_mask, corners, 255);
    std::vector<long> inside(n, 0);
    for (int r = 0; r < scene_labels.rows; ++r) {
      const std::uint8_t* s = scene_labels.ptr<std::uint8_t>(r);
      const std::uint8_t* b = box_mask.ptr<std::uint8_t>(r);
      for (int c = 0; c < scene_labels.cols; ++c) {
        const int k = s[c] - 1;
        if (b[c] && k >= 0 && k < n) ++inside[k];
      }
    }
    for (int k = 0; k < n; ++k) {
      if (k != own && pixels[k] > 0 && inside[k] > 0.05 * pixels[k]) d.box_covers.push_back(scene.object_name(k));
    }
  }
  return d;
}

std::string JointsText(const JointVector& q) {
  std::string s;
  for (int i = 0; i < 6; ++i) Appendf(&s, "%s%.1f", i ? " " : "", RadToDeg(q[i]));
  return s;
}

nlohmann::json NameOrNull(const std::optional<std::string>& s) { return s ? nlohmann::json(*s) : nlohmann::json(); }

}  // namespace

PipelineParams DefaultDemoPipelineParams() {
  PipelineParams p;
  p.objects = ObjectSource::kDepth;
  p.detector.max_detections = 300;
  return p;
}

void SimulatedDemoParams::Validate() const {
  TableOf(*this).Validate();
  pipeline.Validate();
}

std::pair<std::string, std::string> ExecutionTorquePlot(const GraspTrialResult& trial, const std::string& object,
                                                        const std::string& data_name, const std::string& png_name) {
  std::ostringstream data;
  for (size_t i = 0; i < trial.log.size(); i += 5) {  // every 10 ms is plenty for a plot
    data << trial.log[i].t << " " << trial.log[i].wrench.torque_Nm.z() << "\n";
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,520 font ',11'\nset output '" << png_name << "'\n"
     << "set title \"Platform Z torque while grasping the " << object << "\"\n"
     << "set xlabel 'time (s)'\nset ylabel 'M_z (N m)'\nset grid\nset key top right\n"
     << "set arrow from " << trial.close_start_s << ", graph 0 to " << trial.close_start_s
     << ", graph 1 nohead dt 2 lc rgb 'gray40'\n"
     << "set label 'closing' at " << trial.close_start_s << ", graph 0.95 offset 0.5,0\n"
     << "plot '" << data_name << "' using 1:2 with lines lw 2 title 'M_z'\n";
  return {gp.str(), data.str()};
}

SimulatedDemoResult RunSimulatedDemo(const SimulatedDemoParams& params) {
  params.Validate();
  const ClutterParams table = TableOf(params);
  std::unique_ptr<Scene> scene = BuildClutterScene(table, 0);
  GraspPipeline pipeline(PipelineParamsForScene(*scene, table.trial, params.pipeline));
  auto last = std::make_shared<PipelineResult>();
  SimulatedDemoResult r;
  r.model = pipeline.model();
  r.detector = pipeline.Describe();
  r.cell = DescribeCell(params.scene);
  for (int i = 0; i < scene->num_objects(); ++i) r.scene_objects.push_back(scene->object_name(i));
  r.step = ClutterStep(*scene, MakePipelineClutterPlanner(pipeline, false, last), table.trial);
  const PipelineResult& result = *last;
  r.object_source = result.object_source;
  r.pipeline_ms = result.total_ms;
  r.detection_ms = result.detection.total_ms;

  const cv::Mat scene_labels = LabelImageOf(r.step.frame);
  for (const ObjectGrasp& o : result.objects) r.objects.push_back(CheckObject(o, result.object_labels, scene_labels, *scene));
  if (r.step.executed) {
    const Grasp& g = r.step.proposal.ranked.front().grasp;
    for (size_t i = 0; i < r.objects.size(); ++i) {
      const std::optional<Grasp>& og = r.objects[i].grasp.grasp;
      if (og && og->x == g.x && og->y == g.y && og->score == g.score) r.executed = static_cast<int>(i);
    }
    r.executed_object = r.step.target >= 0 ? scene->object_name(r.step.target) : "the background";
    r.peak_abs_mz_nm = ZTorqueStats(r.step.trial.log, r.step.trial.close_start_s).peak_abs_mz_nm;
  }
  for (int i : r.step.lifted) r.lifted.push_back(scene->object_name(i));

  // The pictures.
  const fs::path dir = params.out_dir;
  const cv::Mat bgr = BgrImageOf(r.step.frame);
  cv::Mat canvas = bgr.clone();
  DrawPipelineResult(canvas, result);
  cv::Mat objects16 = cv::Mat::zeros(bgr.size(), CV_16UC1);
  if (!result.object_labels.empty()) result.object_labels.convertTo(objects16, CV_16UC1);
  for (const auto& [name, image] : std::vector<std::pair<std::string, cv::Mat>>{
           {"scene.png", bgr}, {"grasps.png", canvas}, {"scene_labels.png", scene_labels}, {"objects.png", objects16}}) {
    WriteImageAtomic(dir / name, image);
    (image.type() == CV_8UC3 ? r.files : r.label_files).push_back(dir / name);
  }
  if (r.step.executed) {
    const auto [script, data] = ExecutionTorquePlot(r.step.trial, r.executed_object, "mz.dat", "torque.png");
    GnuplotJob job;
    job.script = script;
    job.inputs = {{"mz.dat", data}};
    job.outputs = {{"torque.png", dir / "torque.png"}};
    try {
      RunGnuplot(job);
      r.files.push_back(dir / "torque.png");
    } catch (const DataError& e) {
      r.plot_skipped = OneLine(e.what());  // no gnuplot: the rest of the demo still stands
    }
  }
  return r;
}

nlohmann::json SimulatedDemoJson(const SimulatedDemoResult& r) {
  nlohmann::json objects = nlohmann::json::array();
  for (const DemoObject& d : r.objects) {
    nlohmann::json j = ObjectGraspToJson(d.grasp);
    j["scene_object"] = NameOrNull(d.under_grasp);
    j["own_object"] = NameOrNull(d.own);
    j["grasp_on_own"] = d.grasp_on_own;
    j["box_covers"] = d.box_covers;
    objects.push_back(j);
  }
  nlohmann::json files = nlohmann::json::array();
  for (const fs::path& f : r.files) files.push_back(f.string());
  nlohmann::json labels = nlohmann::json::array();
  for (const fs::path& f : r.label_files) labels.push_back(f.string());
  nlohmann::json exec = nullptr;
  if (r.step.executed) {
    const JointVector& q = r.step.trial.q_grasp;
    exec = {{"object", r.step.target >= 0 ? nlohmann::json(r.executed_object) : nlohmann::json(nullptr)},
            {"lifted", r.step.success()},
            {"lifted_objects", r.lifted},
            {"outcome", ToString(r.step.trial.outcome)},
            {"peak_abs_mz_nm", r.peak_abs_mz_nm},
            {"joints_rad", std::vector<double>(q.data(), q.data() + 6)}};
  }
  return {{"model", r.model.string()},
          {"scene_objects", r.scene_objects},
          {"object_source", r.object_source},
          {"objects", objects},
          {"executed", exec},
          {"failure", r.step.executed ? nlohmann::json(nullptr) : nlohmann::json(r.step.proposal.failure)},
          {"planning_ms", r.step.proposal.planning_ms},
          {"files", files},
          {"label_files", labels},
          {"plot_skipped", r.plot_skipped.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.plot_skipped)}};
}

std::string AngleText(const ObjectGrasp& o) {
  std::string s;
  Appendf(&s, "theta1 %.1f deg -> theta2 ", o.theta1_deg);
  if (o.theta2_deg) {
    Appendf(&s, "%.1f deg", *o.theta2_deg);
  } else {
    s += "none";
  }
  Appendf(&s, " -> %.1f deg (%s)", o.theta_deg, o.fused ? "fused" : "theta1 kept");
  return s;
}

std::string FormatSimulatedDemo(const SimulatedDemoResult& r, std::uint32_t seed) {
  std::string s;
  Appendf(&s, "graspkit demo: %zu objects in the simulated cell (%s), seed %u\nobjects on the table:",
          r.scene_objects.size(), r.cell.c_str(), seed);
  for (const std::string& n : r.scene_objects) s += " " + n;
  Appendf(&s, "\ndetector: %s; objects from the %s; the pipeline took %.0f ms (detection %.0f ms)\n",
          r.detector.c_str(), r.object_source.c_str(), r.pipeline_ms, r.detection_ms);
  for (const DemoObject& d : r.objects) {
    s += FormatObjectGrasp(d.grasp);
    if (d.grasp.grasp) {
      Appendf(&s, "  on: %s; angle: %s\n", d.under_grasp ? d.under_grasp->c_str() : "no object",
              AngleText(d.grasp).c_str());
    }
  }
  if (!r.step.executed) {
    Appendf(&s, "no grasp to execute: %s\n", r.step.proposal.failure.c_str());
  } else {
    Appendf(&s, "executed: the best grasp (score %.3f), on %s", r.step.proposal.ranked.front().grasp.score,
            r.executed_object.c_str());
    if (r.executed >= 0) s += ", " + AngleText(r.objects[r.executed].grasp);
    Appendf(&s, "\n  joints at the grasp (deg): %s\n", JointsText(r.step.trial.q_grasp).c_str());
    Appendf(&s, "  %s: %s%s; peak |Mz| %.4f N m from the start of closing\n",
            r.step.success() ? "lifted" : "not lifted", ToString(r.step.trial.outcome),
            r.step.trial.message.empty() ? "" : (" (" + r.step.trial.message + ")").c_str(), r.peak_abs_mz_nm);
  }
  s += "wrote";
  for (const fs::path& f : r.files) s += " " + f.string();
  s += "\n";
  if (!r.plot_skipped.empty()) s += "torque plot skipped: " + r.plot_skipped + "\n";
  return s;
}

}  // namespace graspkit::sim
