// graspkit sim torque / trials / render: the MuJoCo work cell of SPEC §7-§8.
#include <chrono>
#include <cstdio>
#include <sstream>

#include "commands.h"
#include "graspkit/core/error.h"

#ifdef GRASPKIT_HAVE_SIM
#include <opencv2/core.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/torque_experiment.h"
#include "graspkit/sim/trials.h"
#include "graspkit/vision/draw.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/grasp_detector.h"
#endif
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAVE_SIM
namespace {

namespace fs = std::filesystem;

// Options every sim command shares: which arm, and the high-fidelity models.
struct CellOpts {
  std::string robot = "ur5";
  std::string assets;
};

void AddCellOptions(CLI::App* cmd, CellOpts& o) {
  cmd->add_option("--robot", o.robot, "Arm of the primitive scene, from its DH table: ur5 or ur5e")
      ->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_option(
      "--assets", o.assets,
      "Use the high-fidelity models (Menagerie UR5e + Robotiq 2F-85 + YCB objects) from this folder "
      "(shared/assets/mujoco)");
}

sim::SceneParams SceneFrom(const CellOpts& o) {
  sim::SceneParams p;
  p.robot = RobotModel::FromName(o.robot);
  if (!o.assets.empty()) {
    std::error_code ec;
    if (!fs::is_directory(o.assets, ec)) throw DataError("--assets: no such folder: " + o.assets);
    p.fidelity = sim::SceneFidelity::kHighFidelity;
    p.asset_dir = o.assets;
  }
  return p;
}

std::string CellName(const sim::SceneParams& p) {
  if (p.fidelity == sim::SceneFidelity::kHighFidelity) return "Menagerie UR5e + Robotiq 2F-85 + YCB objects";
  return (p.robot.name() == "ur5e" ? std::string("UR5e") : std::string("UR5")) +
         " (DH capsules) + two-finger gripper";
}

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<std::string> ObjectList(const std::string& spec) {
  if (spec == "all") return sim::BuiltinObjectNames();
  if (spec == "table2") return sim::Table2ObjectNames();
  if (spec == "paper") return sim::PaperObjectNames();
  std::vector<std::string> names = SplitList(spec);
  if (names.empty())
    throw UsageError("--objects: expected all, table2, paper or NAME,NAME..., got \"" + spec + "\"");
  for (const std::string& n : names) sim::BuiltinObject(n);  // names an unknown one
  return names;
}

void WriteTorqueCsv(const fs::path& path, const sim::TorqueExperimentResult& r) {
  std::ostringstream os;
  os << "angle_error_deg,t_s,t_from_close_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n";
  char line[256];
  for (const sim::TorqueRun& run : r.runs) {
    for (const sim::WrenchSample& w : run.log) {
      const auto& f = w.wrench.force_N;
      const auto& m = w.wrench.torque_Nm;
      std::snprintf(line, sizeof line, "%g,%.4f,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", run.angle_error_deg,
                    w.t, w.t - run.close_start_s, f.x(), f.y(), f.z(), m.x(), m.y(), m.z());
      os << line;
    }
  }
  WriteTextFileAtomic(path, os.str());
}

// Mz over time, one curve an angle error (the Fig 14 analogue), through gnuplot. gnuplot's own
// messages never reach our stdout (RunGnuplot), so `--plot F --json` still prints only JSON.
void PlotTorque(const fs::path& png, const sim::TorqueExperimentResult& r) {
  // One data block (two blank lines apart) a run that moved; gnuplot skips leading blank lines,
  // so a run without samples (unreachable) gets no block and no curve rather than an empty one.
  std::ostringstream data, curves;
  int blocks = 0;
  for (const sim::TorqueRun& run : r.runs) {
    if (run.log.empty()) continue;
    for (size_t i = 0; i < run.log.size(); i += 5) {  // every 10 ms is plenty for a plot
      const double t = run.log[i].t - run.close_start_s;
      if (t >= -0.3) data << t << " " << run.log[i].wrench.torque_Nm.z() << "\n";
    }
    data << "\n\n";
    char title[64];
    std::snprintf(title, sizeof title, "angle error %g deg", run.angle_error_deg);
    curves << (blocks ? ", " : "") << "'mz.dat' index " << blocks << " using 1:2 with lines lw 2 title '"
           << title << "'";
    ++blocks;
  }
  if (blocks == 0) throw DataError("--plot: no run moved the arm (all unreachable), nothing to plot");
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,520 font ',11'\nset output 'plot.png'\n"
     << "set title \"Platform Z torque while grasping the " << r.object << " (fixed)\"\n"
     << "set xlabel 'time from the start of closing (s)'\nset ylabel 'M_z (N m)'\nset grid\n"
     << "set key top right\nplot " << curves.str() << "\n";
  GnuplotJob job;
  job.script = gp.str();
  job.inputs = {{"mz.dat", data.str()}};
  job.outputs = {{"plot.png", png}};
  RunGnuplot(job);
}

cv::Mat BgrOf(const sim::RenderedFrame& f) {
  cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data()));
  cv::Mat bgr(f.height, f.width, CV_8UC3);
  for (int r = 0; r < f.height; ++r) {
    for (int c = 0; c < f.width; ++c) {
      const cv::Vec3b& p = rgb.at<cv::Vec3b>(r, c);
      bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(p[2], p[1], p[0]);
    }
  }
  return bgr;
}

nlohmann::json TallyJson(const sim::Tally& t) { return {{"trials", t.trials}, {"success", t.success}}; }

nlohmann::json VariantJson(const sim::TrialsResult& r, const std::string& variant) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [name, t] : r.PerObject(variant)) per[name] = TallyJson(t);
  const sim::VariantSummary s = r.Summarize(variant);
  nlohmann::json j = {{"success_rate", s.tally.rate()},
                      {"per_object", per},
                      {"torque", {{"trials", s.torque_trials},
                                  {"median_peak_abs_mz_nm", s.median_peak_abs_mz_nm},
                                  {"mean_peak_abs_mz_nm", s.mean_peak_abs_mz_nm},
                                  {"mean_abs_mz_nm", s.mean_abs_mz_nm}}}};
  if (variant != "oracle" && s.angle_trials > 0) {
    j["angle_to_oracle"] = {{"trials", s.angle_trials},
                            {"median_deg", s.median_angle_to_oracle_deg},
                            {"mean_deg", s.mean_angle_to_oracle_deg}};
  }
  return j;
}

// The grasp detector behind `sim trials --detector`: the rendered frame's RGB through
// graspkit::nets, timed. "default" is the model `graspkit detect` uses without --model.
struct SimDetector {
  sim::DetectorSourceParams params;
  // Frame times; the first (oneDNN builds its kernels then) is kept apart from the mean.
  std::shared_ptr<std::vector<double>> ms = std::make_shared<std::vector<double>>();
  std::string describe;
  int calls() const { return static_cast<int>(ms->size()); }
  double mean_ms_after_first() const {
    if (ms->size() < 2) return ms->empty() ? 0.0 : ms->front();
    double sum = 0.0;
    for (size_t i = 1; i < ms->size(); ++i) sum += (*ms)[i];
    return sum / static_cast<double>(ms->size() - 1);
  }
};

SimDetector MakeSimDetector(const std::string& model, int threads, const std::string& pick) {
  SimDetector d;
  d.params.pick = sim::ParseGraspPick(pick);
#ifdef GRASPKIT_HAS_NETS
  const fs::path path = ResolveModel(model == "default" ? std::string() : model);
  nets::DetectorOptions options;
  options.threads = threads;
  std::shared_ptr<nets::GraspDetector> detector = nets::CreateGraspDetector(path, options);
  d.describe = detector->Describe();
  d.params.model = path;
  d.params.with_oracle = true;
  d.params.detect = [detector, ms = d.ms](const sim::RenderedFrame& frame) {
    nets::DetectionTiming timing;
    sim::DetectorOutput out;
    out.stage1 = detector->DetectTimed(BgrOf(frame), &timing);
    ms->push_back(timing.total_ms);
    return out;
  };
#else
  (void)threads;
  throw UsageError("--detector " + model +
                   ": this graspkit was built without the detector (configure with -DGRASPKIT_WITH_NETS=ON)");
#endif
  return d;
}

void RegisterTorque(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand(
      "torque", "Paper Fig 14: the platform's Z torque when grasping a fixed object with an angle error");
  struct Opts {
    CellOpts cell;
    std::string object, csv, plot;
    std::vector<double> errors{0.0, 10.0};
    double yaw_deg = 20.0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--object", o->object,
                  "screwdriver, banana, hammer, wrench (paper), or any built-in object")
      ->required();
  cmd->add_option("--angle-error", o->errors,
                  "Angle errors added to the oracle's angle, degrees (comma list)")
      ->delimiter(',');
  cmd->add_option("--yaw", o->yaw_deg, "The object's yaw on the platform, degrees");
  cmd->add_option("--csv", o->csv, "Write the sensor log (every physics step) as CSV");
  cmd->add_option("--plot", o->plot, "Plot Mz over time per angle error (PNG, needs gnuplot)");
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    sim::TorqueExperimentParams p;
    p.object = o->object;
    p.angle_errors_deg = o->errors;
    p.yaw_rad = DegToRad(o->yaw_deg);
    p.scene = SceneFrom(o->cell);
    const sim::TorqueExperimentResult r = sim::RunTorqueExperiment(p);
    if (!o->csv.empty()) WriteTorqueCsv(o->csv, r);
    if (!o->plot.empty()) PlotTorque(o->plot, r);
    const sim::TorqueRun* failed = nullptr;  // the first run that did not grip
    bool any_success = false;
    for (const sim::TorqueRun& run : r.runs) {
      any_success |= run.outcome == sim::TrialOutcome::kSuccess;
      if (run.outcome != sim::TrialOutcome::kSuccess && !failed) failed = &run;
    }
    if (o->json) {
      nlohmann::json runs = nlohmann::json::array();
      for (const sim::TorqueRun& run : r.runs) {
        runs.push_back({{"angle_error_deg", run.angle_error_deg},
                        {"peak_abs_mz_nm", run.peak_abs_mz_nm},
                        {"mean_abs_mz_nm", run.mean_abs_mz_nm},
                        {"outcome", sim::ToString(run.outcome)},
                        {"message", run.message},
                        {"sim_time_s", run.sim_time_s},
                        {"wall_time_s", run.wall_time_s}});
      }
      PrintJson({{"object", r.object}, {"runs", runs}});
    } else {
      std::printf("graspkit sim torque: %s fixed on the platform, %s\n", r.object.c_str(),
                  CellName(p.scene).c_str());
      std::printf("%-18s %-16s %-16s %s\n", "angle error (deg)", "peak |Mz| (N m)", "mean |Mz| (N m)",
                  "grip");
      for (const sim::TorqueRun& run : r.runs) {
        std::printf("%-18g %-16.4f %-16.4f %s%s%s\n", run.angle_error_deg, run.peak_abs_mz_nm,
                    run.mean_abs_mz_nm, sim::ToString(run.outcome), run.message.empty() ? "" : ": ",
                    run.message.c_str());
      }
      std::printf("(|Mz| from the start of closing to the end of a 1 s hold)\n");
      if (!o->csv.empty()) std::printf("wrote %s\n", o->csv.c_str());
      if (!o->plot.empty()) std::printf("wrote %s\n", o->plot.c_str());
    }
    // The results are printed either way; without a single grip there is no torque to compare.
    if (!any_success) {
      char angle[32];
      std::snprintf(angle, sizeof angle, "%g", failed->angle_error_deg);
      throw DataError("no run gripped the " + r.object + " (angle error " + angle +
                      " deg: " + sim::ToString(failed->outcome) +
                      (failed->message.empty() ? std::string() : ": " + failed->message) + ")");
    }
  });
}

void RegisterTrials(CLI::App& sim_cmd) {
  auto* cmd =
      sim_cmd.add_subcommand("trials", "Table 2 in simulation: grasp-and-lift trials at random placements");
  struct Opts {
    CellOpts cell;
    std::string objects = "table2", detector, pick = "centroid";
    int placements = 10, threads = 2;
    std::uint32_t seed = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--objects", o->objects, "all, table2 (default), paper, or NAME,NAME,...");
  cmd->add_option("--placements", o->placements, "Random placements an object")->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", o->seed, "Seed of the placements");
  auto* det = cmd->add_option("--detector", o->detector,
                              "Also grasp from the rendered image through this detector model ('default': the "
                              "one `graspkit detect` uses without --model) and compare it with the oracle over "
                              "the same placements");
  det->check([](const std::string& v) { return v.empty() ? std::string("needs a model path or 'default'") : ""; });
  cmd->add_option("--threads", o->threads, "Threads of the detector")->check(CLI::Range(1, 256))->needs(det);
  cmd->add_option("--pick", o->pick,
                  "Which detected grasp on the object: score (the best, the paper's rule) or centroid (of those "
                  "scoring at least half the best, the nearest to the object's centroid)")
      ->check(CLI::IsMember({"score", "centroid"}))
      ->needs(det);
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    // Everything the command line can get wrong is checked before the model loads.
    sim::TrialsParams p;
    p.objects = ObjectList(o->objects);
    p.placements = o->placements;
    p.seed = o->seed;
    p.scene = SceneFrom(o->cell);
    p.Validate();
    std::unique_ptr<sim::GraspSource> source;
    SimDetector detector;
    if (!o->detector.empty()) {
      detector = MakeSimDetector(o->detector, o->threads, o->pick);
      source = sim::MakeDetectorGraspSource(detector.params);
    } else {
      source = sim::MakeOracleGraspSource();
    }
    const sim::TrialsResult r = sim::RunGraspTrials(p, *source);
    // The headline is the system's own grasp: the detector's last variant (the fused angle once
    // stage 2 exists), else the oracle.
    const std::string primary = r.variants.back();
    if (o->json) {
      nlohmann::json j = VariantJson(r, primary);
      j["source"] = r.source;
      j["realtime_factor"] = r.realtime_factor();
      j["sim_time_s"] = r.sim_time_s;
      j["wall_time_s"] = r.wall_time_s;
      j["physics_steps"] = r.physics_steps;
      j["step_wall_s"] = r.step_wall_s();
      j["scenes_built"] = r.scenes_built;
      j["scene_build_wall_s"] = r.scenes_built ? r.scene_build_wall_s / r.scenes_built : 0.0;
      j["variant"] = primary;
      if (detector.calls() > 0) {
        j["detector"] = {{"model", detector.params.model.string()},
                         {"pick", sim::ToString(detector.params.pick)},
                         {"describe", detector.describe},
                         {"detections", detector.calls()},
                         {"first_ms", detector.ms->front()},
                         {"mean_ms", detector.mean_ms_after_first()}};
      }
      if (r.variants.size() > 1) {
        nlohmann::json v = nlohmann::json::object();
        for (const std::string& name : r.variants) v[name] = VariantJson(r, name);
        j["variants"] = v;
      }
      nlohmann::json trials = nlohmann::json::array();
      for (const sim::TrialRecord& t : r.trials) {
        trials.push_back({{"object", t.object},
                          {"placement", t.placement},
                          {"variant", t.variant},
                          {"x_m", t.x_m},
                          {"y_m", t.y_m},
                          {"yaw_deg", RadToDeg(t.yaw_rad)},
                          {"grasp", t.has_grasp ? GraspToJson(t.grasp) : nlohmann::json(nullptr)},
                          {"outcome", sim::ToString(t.outcome)},
                          {"success", t.outcome == sim::TrialOutcome::kSuccess},
                          {"message", t.message},
                          {"lift_m", t.lift_m},
                          {"peak_abs_mz_nm", t.peak_abs_mz_nm},
                          {"mean_abs_mz_nm", t.mean_abs_mz_nm},
                          {"sim_time_s", t.sim_time_s},
                          {"wall_time_s", t.wall_time_s}});
      }
      j["trials"] = trials;
      PrintJson(j);
      return;
    }
    std::printf("graspkit sim trials: %s grasps, %zu objects x %d placements (seed %u), %s\n",
                r.source.c_str(), p.objects.size(), p.placements, p.seed, CellName(p.scene).c_str());
    std::printf("%-14s", "object");
    for (const std::string& v : r.variants) std::printf(" %10s", v.c_str());
    std::printf("\n");
    for (const std::string& name : p.objects) {
      std::printf("%-14s", name.c_str());
      for (const std::string& v : r.variants) {
        const sim::Tally t = r.PerObject(v)[name];
        std::printf(" %7d/%-2d", t.success, t.trials);
      }
      std::printf("\n");
    }
    std::printf("%-14s", "success rate");
    for (const std::string& v : r.variants) std::printf(" %9.1f%%", 100.0 * r.Total(v).rate());
    std::printf("   (paper, real robot: 88.3%%)\n");
    std::printf("%-14s", "median |Mz|");
    for (const std::string& v : r.variants) std::printf(" %7.4f Nm", r.Summarize(v).median_peak_abs_mz_nm);
    std::printf("   (peak from closing on, successful trials)\n");
    if (r.variants.size() > 1) {
      std::printf("%-14s", "angle-oracle");
      for (const std::string& v : r.variants) {
        const sim::VariantSummary s = r.Summarize(v);
        if (v == "oracle" || s.angle_trials == 0) {
          std::printf(" %10s", "-");
        } else {
          std::printf(" %8.1f d", s.median_angle_to_oracle_deg);
        }
      }
      std::printf("   (median angle to the oracle's grasp, degrees)\n");
    }
    for (const sim::TrialRecord& t : r.trials) {
      if (t.outcome != sim::TrialOutcome::kSuccess) {
        std::printf("  %s #%d (%s): %s: %s\n", t.object.c_str(), t.placement, t.variant.c_str(),
                    sim::ToString(t.outcome), t.message.c_str());
      }
    }
    std::printf("realtime factor %.1f (simulated s per wall-clock s of physics, one thread)\n",
                r.realtime_factor());
    if (detector.calls() > 0) {
      std::printf("detector: %s, %.1f ms a frame after the first (%.0f ms) over %d frames\n",
                  detector.describe.c_str(), detector.mean_ms_after_first(), detector.ms->front(), detector.calls());
    }
  });
}

void RegisterRender(CLI::App& sim_cmd) {
  auto* cmd =
      sim_cmd.add_subcommand("render", "Render the overhead RGB-D camera over one object, to look at");
  struct Opts {
    CellOpts cell;
    std::string object, out, frames, trial_frames;
    double x = 0.0, y = 0.0, yaw_deg = 30.0, fps = 10.0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--object", o->object, "A built-in object (or NAME,NAME,... side by side)")->required();
  cmd->add_option("-o,--out", o->out, "The colour image (PNG)")->required();
  cmd->add_option("--frames", o->frames,
                  "Also write the Cornell-style frame here: r.png, d.tiff (metres), mask.png (0 background, "
                  "k object k, 255 robot), camera.json, X_BC.json, grasp.json (the oracle's) and grasp.png");
  cmd->add_option("--trial-frames", o->trial_frames, "Run the oracle grasp and write its frames here (PNG)");
  cmd->add_option("--fps", o->fps, "Frame rate of --trial-frames")->check(CLI::Range(0.5, 100.0));
  cmd->add_option("--x", o->x, "Object position on the platform, x (m)");
  cmd->add_option("--y", o->y, "Object position on the platform, y (m)");
  cmd->add_option("--yaw", o->yaw_deg, "Object yaw, degrees");
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    sim::SceneParams p = SceneFrom(o->cell);
    const std::vector<std::string> names = SplitList(o->object);
    if (names.empty()) throw UsageError("--object: expected a name, got \"" + o->object + "\"");
    for (size_t i = 0; i < names.size(); ++i) {
      sim::ObjectPlacement pl;
      pl.model = sim::BuiltinObject(names[i]);
      // One object at (x, y); several on a 3-wide grid around it.
      const bool grid = names.size() > 1;
      pl.x_m = o->x + (grid ? 0.15 * (static_cast<int>(i % 3) - 1) : 0.0);
      pl.y_m = o->y + (grid ? 0.12 * (1 - static_cast<int>(i / 3)) : 0.0);
      pl.yaw_rad = DegToRad(o->yaw_deg);
      p.objects.push_back(pl);
    }
    sim::Scene scene(p);
    scene.Settle(0.3);
    sim::Renderer renderer(scene);
    const auto render0 = std::chrono::steady_clock::now();
    const sim::RenderedFrame f = renderer.Render(scene);
    const double render_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - render0).count();
    const cv::Mat bgr = BgrOf(f);
    WriteImageAtomic(o->out, bgr);
    const sim::GraspCandidate grasp = sim::OracleGrasp(scene, 0);
    std::vector<std::string> written{o->out};
    if (!o->frames.empty()) {
      const fs::path dir(o->frames);
      fs::create_directories(dir);
      const cv::Mat depth(f.height, f.width, CV_32FC1, const_cast<float*>(f.depth_m.data()));
      const cv::Mat mask(f.height, f.width, CV_8UC1, const_cast<std::uint8_t*>(f.segmentation.data()));
      cv::Mat drawn = bgr.clone();
      DrawGrasps(drawn, {grasp.grasp});
      WriteImageAtomic(dir / "r.png", bgr);
      WriteImageAtomic(dir / "d.tiff", depth);
      WriteImageAtomic(dir / "mask.png", mask);
      WriteImageAtomic(dir / "grasp.png", drawn);
      WriteTextFileAtomic(dir / "camera.json", IntrinsicsToJson(scene.camera()).dump(2) + "\n");
      WriteTextFileAtomic(dir / "X_BC.json", HandEyeToJson(scene.X_BC()).dump(2) + "\n");
      WriteTextFileAtomic(dir / "grasp.json", GraspToJson(grasp.grasp).dump(2) + "\n");
      for (const char* n :
           {"r.png", "d.tiff", "mask.png", "grasp.png", "camera.json", "X_BC.json", "grasp.json"}) {
        written.push_back((dir / n).string());
      }
    }
    std::string outcome;
    if (!o->trial_frames.empty()) {
      const fs::path dir(o->trial_frames);
      fs::create_directories(dir);
      const GripperPose pose = GraspToBaseAtDepth(grasp.grasp, *grasp.depth_m, scene.camera(), scene.X_BC());
      int frame = 0;
      double next_t = 0.0;
      const sim::GraspTrialResult r = sim::RunGraspTrial(scene, 0, pose, {}, [&](sim::Scene& s, double t) {
        if (t + 1e-9 < next_t) return;
        next_t += 1.0 / o->fps;
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", frame++);
        WriteImageAtomic(dir / name, BgrOf(renderer.Render(s)));
      });
      outcome = sim::ToString(r.outcome);
      written.push_back((dir / "frame_*.png").string() + " (" + std::to_string(frame) + " frames, grasp " +
                        outcome + ")");
    }
    if (o->json) {
      PrintJson({{"object", o->object},
                 {"written", written},
                 {"oracle_grasp", GraspToJson(grasp.grasp)},
                 {"render_wall_s", render_wall_s},
                 {"trial", outcome.empty() ? nlohmann::json() : nlohmann::json(outcome)}});
      return;
    }
    for (const std::string& w : written) std::printf("wrote %s\n", w.c_str());
  });
}

}  // namespace

void RegisterSim(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("sim", "MuJoCo simulation: the paper's torque experiment and Table 2 grasp trials");
  cmd->require_subcommand(1);
  RegisterTorque(*cmd);
  RegisterTrials(*cmd);
  RegisterRender(*cmd);
}

#else

void RegisterSim(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "MuJoCo simulation (not in this build)");
  cmd->allow_extras();
  cmd->callback(
      [] { throw DataError("this graspkit was built without MuJoCo (libmujoco-dev) and EGL: no sim"); });
}

#endif

}  // namespace graspkit::cli
