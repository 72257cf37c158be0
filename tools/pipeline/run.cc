#include "tools/config/method.h"
#include "tools/pipeline/run.h"

#include "tools/pipeline/external.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "tools/io/csv.h"
#include "tools/dataset/dataset.h"
#include "tools/pipeline/estimate.h"
#include "tools/pipeline/estimate_dataset.h"
#include "tools/pipeline/estimate_vo.h"
#include "tools/dataset/stereo_folder.h"
#include "tools/eval/evaluate.h"
#include "tools/simulate/simulate.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string F(double v, int decimals) { return FormatFixedOrNa(v, decimals); }

// The progress line: "\r[name] stage  42%" on a terminal, nothing otherwise.
class Progress {
 public:
  Progress(bool on, std::string name) : on_(on), name_(std::move(name)) {}
  void Show(const std::string& stage, double fraction) {
    if (!on_) return;
    std::fprintf(stderr, "\r\033[K[%s] %s %3.0f%%", name_.c_str(), stage.c_str(), 100.0 * std::clamp(fraction, 0.0, 1.0));
    std::fflush(stderr);
  }
  void Done() {
    if (on_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool on_;
  std::string name_;
};

// Satellites with an L1 phase per epoch, for the systems the receiver tracks.
void SatelliteCounts(const gnss::ObsData& obs, RunFigures* f) {
  std::vector<int> n;
  for (const auto& e : obs.epochs) {
    int k = 0;
    for (const auto& s : e.sats)
      for (const auto& sig : s.signals)
        if (sig.code.size() >= 1 && sig.code[0] == '1' && std::isfinite(sig.phase_cyc)) {
          ++k;
          break;
        }
    n.push_back(k);
  }
  if (n.empty()) return;
  std::vector<int> sorted = n;
  std::sort(sorted.begin(), sorted.end());
  f->sats_median = sorted[sorted.size() / 2];
  f->sats_min = sorted.front();
  f->sats_max = sorted.back();
}

EstimatorParams ParamsOf(const EstimatorRun& r) {
  if (!r.params_file.empty()) return LoadEstimatorParams(r.params_file);
  if (!r.params_yaml.empty()) return ParseEstimatorParams(r.params_yaml, r.where + ".params");
  return EstimatorParams{};
}

std::string ReportMarkdown(const Scenario& s, const Simulation& sim, const RunFigures& f, const Evaluation& ev,
                           const std::vector<std::string>& plots) {
  std::ostringstream r;
  r << "# Run report: " << s.name << "\n\n";
  r << "Scenario `" << (s.file.empty() ? "(built-in)" : s.file) << "`, seed " << s.seed << ", start "
    << s.start.ToString() << " GPS time. Software gvo-testbed.\n\n";
  if (!f.warnings.empty()) {
    r << "## Warnings\n\n";
    for (const auto& w : f.warnings) r << "- **WARNING:** " << w << "\n";
    r << "\nThe figures below come from a run that did not go as planned.\n\n";
  }
  r << "## The run\n\n";
  r << "| item | value |\n|---|---|\n";
  r << "| vehicle | " << (sim.physics() ? "MuJoCo skid-steer UGV (" + F(s.vehicle.mass_kg, 0) + " kg)" : "kinematic path")
    << " |\n";
  r << "| driven distance | " << F(f.distance_m, 1) << " m in " << F(f.duration_s, 1) << " s |\n";
  r << "| GNSS | " << (s.emulator.use_gps ? "GPS L1" : "") << (s.emulator.use_gps && s.emulator.use_galileo ? " + " : "")
    << (s.emulator.use_galileo ? "Galileo E1" : "") << ", " << sim.gnss.obs.epochs.size() << " epochs at "
    << F(s.emulator.interval_s, 1) << " s, mask " << F(s.emulator.elevation_mask_deg, 0) << " deg |\n";
  r << "| satellites with L1 phase per epoch | median " << f.sats_median << ", min " << f.sats_min << ", max "
    << f.sats_max << " |\n";
  if (sim.physics()) {
    const auto& u = sim.ugv;
    r << "| path tracking | cross-track RMS " << F(u.cross_track_rms_m, 3) << " m, max " << F(u.cross_track_max_m, 3)
      << " m |\n";
    r << "| skid | lateral speed RMS " << F(u.lateral_rms_mps, 3) << " m/s (max " << F(u.lateral_max_mps, 3)
      << "), forward slip RMS " << F(100 * u.forward_slip_rms, 1) << " % |\n";
    r << "| wheel odometry at the end | " << F(u.wheel_odometry_error_m, 2) << " m, heading "
      << F(u.wheel_odometry_heading_deg, 1) << " deg |\n";
    long blocked = 0;
    for (const auto& kv : sim.blocked_by) blocked += kv.second;
    r << "| sky rays | " << sim.occlusion_rays << " cast, " << blocked << " blocked";
    for (const auto& kv : sim.blocked_by) r << "; " << kv.first << " " << kv.second;
    r << " |\n";
    if (s.emulator.mp_wall_alpha > 0.0)
      r << "| wall reflections | " << sim.wall_reflections << " queries found a reflecting wall (multipath wall_alpha "
        << F(s.emulator.mp_wall_alpha, 2) << ") |\n";
  }
  r << "\n## Drift\n\n";
  r << "Segments start every " << F(s.evaluation.segment_spacing_m, 0)
    << " m of ground-truth distance; the drift is the error of the estimated displacement over the segment "
       "(antenna, 3-D).\n\n";
  r << "| method | epochs |";
  const auto& lengths = s.evaluation.segment_lengths_m;
  for (double L : lengths) r << " " << F(L, 0) << " m mean (%) | " << F(L, 0) << " m max |";
  r << " final drift | APE RMSE | per-epoch median |\n|---|---|";
  for (size_t i = 0; i < lengths.size(); ++i) r << "---|---|";
  r << "---|---|---|\n";
  for (const auto& m : f.methods) {
    r << "| " << m.label << " | " << m.epochs << " |";
    for (const auto& d : m.drift) {
      if (d.count == 0) r << " n/a | n/a |";
      else r << " " << F(d.mean_m, 3) << " m (" << F(d.mean_pct, 2) << " %) | " << F(d.max_m, 3) << " m |";
    }
    r << " " << F(m.final_drift_m, 3) << " m | " << F(m.ape_rmse_m, 3) << " m | "
      << (m.method == MethodName(Method::kExternal) ? std::string("n/a") : F(m.median_update_us, 0) + " us") << " |\n";
  }
  r << "\nSegment counts:";
  if (!f.methods.empty())
    for (const auto& d : f.methods.front().drift) r << " " << d.count << " of " << F(d.length_m, 0) << " m;";
  r << " the APE is " << (s.evaluation.align ? "after SE(3) alignment" : "without alignment") << ".";
  r << " Estimates are interpolated to the " << F(s.truth_rate_hz, 0) << " Hz truth:";
  for (const auto& m : ev.methods) r << " " << m.label << " " << (m.interpolation.empty() ? "linear" : m.interpolation) << ";";
  r << " (wnoa: along the estimator's continuous-time WNOA trajectory).\n\n";
  if (!f.gates.empty()) {
    r << "## Gates\n\n" << (f.GatesPass() ? "All gates pass." : "**A gate failed: `gvo run` exits 1.**")
      << "\n\n| estimator | metric | value | largest passing | result |\n|---|---|---|---|---|\n";
    for (const auto& g : f.gates)
      r << "| " << g.gate.label << " | " << g.gate.metric << " | " << (std::isfinite(g.value) ? F(g.value, 4) : "not measured")
        << " | " << F(g.gate.max, 4) << " | " << (g.pass ? "pass" : "**FAIL**") << " |\n";
    r << "\n";
  }
  r << ExternalsMarkdown(f);
  r << "## Plots\n\n";
  for (const auto& p : plots) r << "![" << p << "](evaluation/" << p << ")\n\n";
  for (const auto& n : ev.notes) r << "- " << n << "\n";
  r << "\n## Timing\n\n| stage | wall time |\n|---|---|\n";
  if (sim.physics())
    r << "| physics | " << F(f.physics_s, 2) << " s (" << F(f.physics_rtf, 0) << "x real time, "
      << sim.ugv.steps << " steps) |\n";
  r << "| GNSS emulation | " << F(sim.emulate_ms / 1000.0, 3) << " s |\n";
  if (f.stereo_frames > 0) {
    r << "| stereo rendering | " << F(f.render_s, 2) << " s (" << f.stereo_frames << " pairs, "
      << F(f.stereo_frames / std::max(f.render_s, 1e-9), 1) << " pairs/s) |\n";
    if (f.png_frames > 0) r << "| PNG encoding (own thread, beside the rendering) | " << F(f.png_s, 2) << " s |\n";
    else r << "| PNG encoding | none: camera.in_memory (the pairs went to VO in memory) |\n";
    if (f.vo_s > 0.0) r << "| VO (own thread, beside the rendering) | " << F(f.vo_s, 2) << " s |\n";
    r << "| stereo stage in all (rendering, PNG and VO overlapped) | " << F(f.stereo_wall_s, 2) << " s |\n";
  }
  r << "| simulate in all | " << F(f.simulate_s, 2) << " s |\n";
  for (const auto& m : f.methods) r << "| " << m.label << " | " << F(m.estimate_s, 3) << " s |\n";
  r << "| whole run | " << F(f.total_s, 2) << " s (" << F(f.duration_s / std::max(f.total_s, 1e-9), 2)
    << "x real time for the " << F(f.duration_s, 1) << " s drive) |\n";
  r << "\nFiles: `dataset/` (the DATASET; `dataset/sim/world.xml` opens in `mujoco-simulate`), one folder per "
       "estimator, `evaluation/metrics.json`, `run.json`.\n";
  return r.str();
}

}  // namespace

nlohmann::json FiguresJson(const RunFigures& f, bool with_timing) {
  nlohmann::json j;
  j["name"] = f.name;
  j["distance_m"] = f.distance_m;
  j["duration_s"] = f.duration_s;
  j["satellites"] = {{"median", f.sats_median}, {"min", f.sats_min}, {"max", f.sats_max}};
  j["warnings"] = f.warnings;
  for (const auto& m : f.methods) {
    nlohmann::json mj;
    mj["label"] = m.label;
    mj["method"] = m.method;
    mj["epochs"] = m.epochs;
    mj["ape_rmse_m"] = m.ape_rmse_m;
    mj["final_drift_m"] = m.final_drift_m;
    mj["drift_from_start_max_m"] = m.drift_from_start_max_m;
    for (const auto& d : m.drift)
      mj["drift"].push_back({{"length_m", d.length_m},
                             {"count", d.count},
                             {"mean_m", d.mean_m},
                             {"median_m", d.median_m},
                             {"max_m", d.max_m},
                             {"mean_pct", d.mean_pct},
                             {"segments_m", d.errors_m}});
    if (with_timing) mj["timing"] = {{"estimate_s", m.estimate_s}, {"per_epoch_median_us", m.median_update_us}};
    j["methods"].push_back(mj);
  }
  for (const auto& x : f.externals) {
    nlohmann::json xj = {{"label", x.label},     {"command", x.command},         {"ok", x.ok},
                         {"failure", x.failure}, {"exit_status", x.exit_status}, {"signal", x.signal},
                         {"timed_out", x.timed_out}};
    if (!x.ok) xj["stderr_tail"] = x.stderr_tail;  // a working estimator's chatter (timings) stays out
    if (with_timing) xj["wall_s"] = x.wall_s;
    j["external_estimators"].push_back(xj);
  }
  for (const auto& g : f.gates)
    j["gates"].push_back({{"label", g.gate.label}, {"metric", g.gate.metric}, {"max", g.gate.max},
                          {"value", std::isfinite(g.value) ? nlohmann::json(g.value) : nlohmann::json(nullptr)},
                          {"pass", g.pass}});
  if (with_timing)
    j["timing"] = {{"physics_s", f.physics_s},
                   {"physics_realtime_factor", f.physics_rtf},
                   {"simulate_s", f.simulate_s},
                   {"stereo",
                    {{"pairs", f.stereo_frames},
                     {"png_pairs", f.png_frames},
                     {"in_memory", f.in_memory},
                     {"render_s", f.render_s},
                     {"png_s", f.png_s},
                     {"vo_s", f.vo_s},
                     {"stage_s", f.stereo_wall_s}}},
                   {"total_s", f.total_s},
                   {"realtime_factor", f.total_s > 0.0 ? f.duration_s / f.total_s : 0.0}};
  return j;
}

namespace {

// VO on the rendered pairs as they come, on its own thread beside the renderer
// (tools/simulate/stereo_pipeline.h). The pairs are the pixels the PNGs hold (lossless),
// so the result is the one `gvo estimate --stereo` gives on the dataset.
class VoSink : public StereoSink {
 public:
  explicit VoSink(const est::VoOptions& options) : options_(options) {}
  void Begin(const std::string& stereo_dir, size_t n_frames) override {
    folder_ = OpenStereoCalibration(stereo_dir, n_frames);
    vo_ = std::make_unique<est::StereoVo>(folder_.rig, options_);
    worker_ = std::make_unique<StereoWorker>([this](size_t k, const cv::Mat& left, const cv::Mat& right) {
      const auto t0 = Clock::now();
      vo_->AddFrame(folder_.t_s[k], left, right);
      run_.estimate_s += Since(t0);
    });
  }
  void Push(size_t k, const cv::Mat& left, const cv::Mat& right) override { worker_->Push(k, left, right); }
  void Finish() override {
    worker_->Finish();
    run_.frames = vo_->frames();
    done_ = true;
  }
  bool done() const { return done_; }
  const VoRun& run() const { return run_; }
  const StereoFolder& folder() const { return folder_; }

 private:
  est::VoOptions options_;
  StereoFolder folder_;
  std::unique_ptr<est::StereoVo> vo_;
  std::unique_ptr<StereoWorker> worker_;
  VoRun run_;
  bool done_ = false;
};

// VO runs once for every stereo method with the same parameters, during the rendering (it
// keeps the observations the tight fusion needs; the poses do not depend on that). With
// camera.in_memory there are no PNGs to run another on. Null without a stereo method; vo_key
// receives the parameters it runs with.
std::unique_ptr<VoSink> PlanVoSink(const Scenario& s, const std::vector<EstimatorParams>& params,
                                   std::string* vo_key_out) {
  std::unique_ptr<VoSink> vo_sink;
  std::string& vo_key = *vo_key_out;
  for (size_t i = 0; i < s.estimators.size(); ++i) {
    const EstimatorRun& e = s.estimators[i];
    if (!NeedsStereo(e.method)) continue;
    const std::string key = e.params_file + "\n" + e.params_yaml;
    if (!vo_sink) {
      est::VoOptions vo_options = params[i].vo;
      vo_options.keep_observations = true;
      vo_sink = std::make_unique<VoSink>(vo_options);
      vo_key = key;
    } else if (key != vo_key && s.camera.in_memory) {
      throw InputError(e.where + ": camera.in_memory runs VO once, with the parameters of the first stereo method; "
                       "expected the same params for every stereo method (or camera.in_memory: false)");
    }
  }
  return vo_sink;
}

// Each method's figures from the evaluation, under the scenario's labels (not the folder names).
void FillMethodFigures(Evaluation* ev_out, RunFigures* f_out) {
  Evaluation& ev = *ev_out;
  RunFigures& f = *f_out;
  for (size_t i = 0; i < ev.methods.size() && i < f.methods.size(); ++i) {
    ev.methods[i].label = f.methods[i].label;
    const MethodResult& mr = ev.methods[i];
    MethodFigures& m = f.methods[i];
    m.ape_rmse_m = mr.ape.rmse;
    m.final_drift_m = mr.drift_from_start_final_m;
    m.drift_from_start_max_m = mr.drift_from_start_max_m;
    auto figures_of = [](const DriftSummary& ds) {
      MethodFigures::Drift d;
      d.length_m = ds.length_m;
      d.count = ds.m.count;
      d.mean_m = ds.m.mean;
      d.median_m = ds.m.median;
      d.max_m = ds.m.max;
      d.mean_pct = ds.pct.mean;
      return d;
    };
    for (const auto& ds : mr.drift) {
      MethodFigures::Drift d = figures_of(ds);
      for (const auto& seg : mr.segments)
        if (seg.length_m == ds.length_m) d.errors_m.push_back(seg.error_m);
      m.drift.push_back(d);
    }
    for (const auto& ds : mr.vehicle_drift) m.vehicle_drift.push_back(figures_of(ds));
  }
}

}  // namespace

RunFigures RunScenario(const Scenario& s, const std::string& out_dir, const RunOptions& opt) {
  const auto t_start = Clock::now();
  RunFigures f;
  f.name = s.name;
  f.dir = out_dir;
  // the parameters first: a bad one fails before minutes of simulation
  std::vector<EstimatorParams> params;
  for (const auto& e : s.estimators) {
    if (e.method == Method::kExternal) CheckExternal(e);  // its placeholders and params, before minutes of simulation
    params.push_back(e.method == Method::kExternal ? EstimatorParams{} : ParamsOf(e));
  }

  std::string vo_key;
  std::unique_ptr<VoSink> vo_sink = PlanVoSink(s, params, &vo_key);

  Progress progress(opt.progress, s.name);
  DatasetStaging stage(out_dir, {"report.md", "run.json"});
  const auto t_sim = Clock::now();
  const Simulation sim = RunSimulation(s, [&](const std::string& st, double fr) { progress.Show(st, fr); });
  const std::string dataset = stage.PathOf("dataset/meta.yaml");
  const std::string dataset_dir = fs::path(dataset).parent_path().string();
  fs::remove_all(dataset_dir);
  DatasetWriteStats ws;
  if (vo_sink) progress.Show("render+vo", 0.0);
  WriteDataset(dataset_dir, sim, &ws, vo_sink.get());
  f.stereo_frames = ws.stereo_frames;
  f.png_frames = ws.png_frames;
  f.render_s = ws.render_s;
  f.png_s = ws.png_s;
  f.stereo_wall_s = ws.stereo_wall_s;
  f.in_memory = s.camera.in_memory;
  f.simulate_s = Since(t_sim);
  f.physics_s = sim.physics_ms / 1000.0;
  f.physics_rtf = sim.physics() ? sim.ugv.realtime_factor : 0.0;
  f.warnings = sim.ugv.warnings;
  f.distance_m = sim.path_length_m;
  f.duration_s = sim.duration_s;
  SatelliteCounts(sim.gnss.obs, &f);

  std::vector<EstimateFolder> folders;
  StereoFolder stereo;
  VoRun vo_run;
  bool have_vo = false;
  if (vo_sink && vo_sink->done()) {
    stereo = vo_sink->folder();
    stereo.dir = "dataset/stereo";  // as seen from the run folder
    vo_run = vo_sink->run();
    f.vo_s = vo_run.estimate_s;
    have_vo = true;
  }
  bool vo_counted = false;  // the shared VO's time goes to the first stereo method
  const Truth truth = LoadTruth(dataset_dir);
  for (size_t i = 0; i < s.estimators.size(); ++i) {
    const EstimatorRun& e = s.estimators[i];
    progress.Show(e.label, 0.0);
    const std::string dir = fs::path(stage.PathOf(e.label + "/solution.json")).parent_path().string();
    fs::remove_all(dir);
    if (e.method == Method::kExternal) {
      RunExternalEstimator(s, e, dataset_dir, dir, truth, fs::path(dataset_dir).parent_path().string(), out_dir,
                           &folders, &f);
      progress.Show(e.label, 1.0);
      continue;
    }
    const bool needs_vo = NeedsStereo(e.method);
    double vo_s = 0.0;
    if (needs_vo) {
      const std::string key = e.params_file + "\n" + e.params_yaml;
      if (!have_vo || key != vo_key) {  // other VO parameters: VO again, on the PNGs
        stereo = OpenStereoFolder(dataset_dir);
        est::VoOptions vo_options = params[i].vo;
        vo_options.keep_observations = true;
        vo_run = RunVo(stereo, vo_options, false);
        stereo.dir = "dataset/stereo";
        vo_key = key;
        have_vo = true;
        vo_s = vo_run.estimate_s;
        f.vo_s += vo_s;
      } else if (!vo_counted) {
        vo_s = vo_run.estimate_s;
      }
      vo_counted = true;
    }
    MethodFigures m;
    m.label = e.label;
    m.method = MethodName(e.method);
    EstimateDatasetOptions eo;
    if (needs_vo) eo.vo = &vo_run, eo.stereo = &stereo;
    // paths as seen from the run folder, which is staged elsewhere until it is complete
    eo.obs_label = "dataset/gnss/obs.rnx";
    eo.nav_label = "dataset/gnss/nav.rnx";
    const Method method = e.method;
    const DatasetEstimate de = EstimateDataset(method, dataset_dir, s.vehicle.r_rv_inv, params[i], dir, eo);
    m.epochs = de.epochs;
    m.estimate_s = de.estimate_s + (method == Method::kVo ? 0.0 : vo_s);
    m.median_update_us = de.median_update_us;
    folders.push_back(ReadEstimateFolder(dir));
    f.methods.push_back(m);
    progress.Show(e.label, 1.0);
  }
  progress.Show("evaluate", 0.0);
  if (folders.empty())
    throw InputError(s.file + ": no estimator gave a trajectory to evaluate: " + ExternalFailures(f));
  Evaluation ev = Evaluate(truth, folders, s.evaluation);
  ev.truth.path = "dataset";  // relative to the run folder, as above
  for (size_t i = 0; i < ev.methods.size() && i < f.methods.size(); ++i) ev.methods[i].dir = f.methods[i].label;
  FillMethodFigures(&ev, &f);
  const std::string eval_dir = fs::path(stage.PathOf("evaluation/metrics.json")).parent_path().string();
  WriteEvaluation(eval_dir, ev);
  std::vector<std::string> plots;
  for (const auto& entry : fs::directory_iterator(eval_dir))
    if (entry.path().extension() == ".png") plots.push_back(entry.path().filename().string());
  std::sort(plots.begin(), plots.end());
  f.gates = CheckGates(s.gates, f);
  f.total_s = Since(t_start);
  WriteFileAtomically(stage.PathOf("report.md"), ReportMarkdown(s, sim, f, ev, plots));
  WriteFileAtomically(stage.PathOf("run.json"), FiguresJson(f, true).dump(2) + "\n");
  progress.Done();
  stage.Commit();
  f.total_s = Since(t_start);
  return f;
}

std::vector<std::string> ScenarioFiles(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_regular_file() && (e.path().extension() == ".yaml" || e.path().extension() == ".yml"))
        files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path + ": the folder holds no scenario (*.yaml) files");
    return files;
  }
  if (!fs::exists(path, ec)) throw InputError(path + ": no such scenario file or folder");
  return {path};
}

std::string SummaryMarkdown(const std::vector<RunFigures>& runs) {
  std::ostringstream r;
  r << "# Summary of " << runs.size() << " runs\n\n";
  // the labels and segment lengths of all runs, in first-seen order
  std::vector<std::string> labels;
  std::vector<double> lengths;
  for (const auto& f : runs)
    for (const auto& m : f.methods) {
      if (std::find(labels.begin(), labels.end(), m.label) == labels.end()) labels.push_back(m.label);
      for (const auto& d : m.drift)
        if (std::find(lengths.begin(), lengths.end(), d.length_m) == lengths.end()) lengths.push_back(d.length_m);
    }
  std::sort(lengths.begin(), lengths.end());
  r << "Drift: mean error of the estimated displacement over segments of the given length (3-D, antenna), "
       "in metres and in % of the length. A pooled row averages every segment of its runs (of one folder, "
       "or of all).\n\n";
  for (double L : lengths) {
    r << "## " << F(L, 0) << " m segments\n\n| run | distance | satellites (median / min / max) |";
    for (const auto& l : labels) r << " " << l << " |";
    r << "\n|---|---|---|";
    for (size_t i = 0; i < labels.size(); ++i) r << "---|";
    r << "\n";
    std::vector<std::vector<double>> pooled(labels.size()), group_pooled(labels.size());
    auto pooled_row = [&](const std::string& title, std::vector<std::vector<double>>* pools) {
      r << "| **" << title << "** | | |";
      for (auto& p : *pools) {
        if (p.empty()) {
          r << " - |";
          continue;
        }
        double sum = 0;
        for (double x : p) sum += x;
        const double mean = sum / p.size();
        r << " **" << F(mean, 3) << " m (" << F(100.0 * mean / L, 2) << " %)**, n=" << p.size() << " |";
        p.clear();
      }
      r << "\n";
    };
    std::set<std::string> groups;
    for (const auto& f : runs) groups.insert(f.group);
    for (size_t fi = 0; fi < runs.size(); ++fi) {
      const RunFigures& f = runs[fi];
      r << "| " << f.name << (f.warnings.empty() ? "" : " (warnings)") << " | " << F(f.distance_m, 0) << " m | "
        << f.sats_median << " / " << f.sats_min << " / " << f.sats_max << " |";
      for (size_t li = 0; li < labels.size(); ++li) {
        std::string cell = " - |";
        for (const auto& m : f.methods)
          if (m.label == labels[li])
            for (const auto& d : m.drift)
              if (d.length_m == L && d.count > 0) {
                cell = " " + F(d.mean_m, 3) + " m (" + F(d.mean_pct, 2) + " %, n=" + std::to_string(d.count) + ") |";
                pooled[li].insert(pooled[li].end(), d.errors_m.begin(), d.errors_m.end());
                group_pooled[li].insert(group_pooled[li].end(), d.errors_m.begin(), d.errors_m.end());
              }
        r << cell;
      }
      r << "\n";
      // several groups (folders): a pooled row closes each one
      if (groups.size() > 1 && (fi + 1 == runs.size() || runs[fi + 1].group != f.group))
        pooled_row("pooled " + f.group, &group_pooled);
    }
    pooled_row(groups.size() > 1 ? "pooled, all runs" : "pooled", &pooled);
    r << "\n\n";
  }
  r << "## Final drift (end of run)\n\n| run |";
  for (const auto& l : labels) r << " " << l << " |";
  r << "\n|---|";
  for (size_t i = 0; i < labels.size(); ++i) r << "---|";
  r << "\n";
  for (const auto& f : runs) {
    r << "| " << f.name << " |";
    for (const auto& l : labels) {
      std::string cell = " - |";
      for (const auto& m : f.methods)
        if (m.label == l) cell = " " + F(m.final_drift_m, 3) + " m |";
      r << cell;
    }
    r << "\n";
  }
  bool any = false;
  for (const auto& f : runs)
    for (const auto& w : f.warnings) {
      if (!any) r << "\n## Warnings\n\n";
      any = true;
      r << "- " << f.name << ": " << w << "\n";
    }
  int n_gates = 0, n_failed = 0;
  for (const auto& f : runs)
    for (const auto& g : f.gates) ++n_gates, n_failed += g.pass ? 0 : 1;
  if (n_gates > 0) {
    r << "\n## Gates\n\n" << n_gates - n_failed << " of " << n_gates << " gates pass"
      << (n_failed ? "; `gvo run` exits 1. Failed:" : ".") << "\n\n";
    for (const auto& f : runs)
      for (const auto& g : f.gates)
        if (!g.pass)
          r << "- " << f.name << ": " << g.gate.label << " " << g.gate.metric << " = "
            << (std::isfinite(g.value) ? F(g.value, 4) : "not measured") << ", largest passing " << F(g.gate.max, 4)
            << "\n";
  }
  r << "\nEach run's report: `<run>/report.md`.\n";
  return r.str();
}

}  // namespace gvo::tools
