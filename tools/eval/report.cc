#include "tools/eval/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/error.h"
#include "sensors/gnss/gps_time.h"
#include "tools/io/csv.h"
#include "tools/eval/evaluate.h"
#include "tools/eval/plot.h"

namespace gvo::tools {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kPlotNames[] = {"overhead.png", "error_vs_distance.png", "segment_drift.png", "satellites.png"};

// The time origin of the time axes: the first truth sample, or for a static
// truth the earliest estimate epoch.
double TimeReference(const Evaluation& ev) {
  if (!ev.truth.is_static() && !ev.truth_enu.empty()) return ev.truth_enu.front().t_s;
  double t = std::numeric_limits<double>::infinity();
  for (const auto& m : ev.methods)
    if (!m.est_enu.empty()) t = std::min(t, m.est_enu.front().t_s);
  return std::isfinite(t) ? t : 0.0;
}

std::string TimeAxisLabel(double t_ref) {
  const gnss::GpsTime t = gnss::GpsTime::FromSecondsSinceEpoch(t_ref);
  return "time since GPS week " + std::to_string(t.week()) + " tow " + FormatFixed(t.tow_s(), 1) + " (s)";
}

using Plots = std::vector<std::pair<std::string, std::string>>;
const plot::Color kTruthColor{0, 0, 0};

// overhead.png: truth and every estimate, east vs north, equal aspect
void OverheadPlot(const Evaluation& ev, Plots* plots) {
  using plot::Series;
  Plots& out = *plots;
  std::vector<Series> s;
  Series truth;
  truth.name = ev.truth.is_static() ? "truth (static point)" : "truth";
  truth.color = kTruthColor;
  for (const auto& p : ev.truth_enu) truth.xs.push_back(p.r.x()), truth.ys.push_back(p.r.y());
  if (ev.truth.is_static()) truth.line = false, truth.marker = plot::Marker::kCross;
  s.push_back(truth);
  for (size_t i = 0; i < ev.methods.size(); ++i) {
    const MethodResult& m = ev.methods[i];
    Series e;
    e.name = m.label;
    e.color = plot::PaletteColor(static_cast<int>(i));
    for (size_t k = 0; k < m.est_enu.size(); ++k) {
      if (k > 0 && m.est_enu[k].t_s - m.est_enu[k - 1].t_s > ev.options.max_gap_s)
        e.xs.push_back(kNaN), e.ys.push_back(kNaN);  // break the line at a gap
      e.xs.push_back(m.est_enu[k].r.x());
      e.ys.push_back(m.est_enu[k].r.y());
    }
    s.push_back(e);
  }
  if (!ev.truth.is_static()) {
    Series start;
    start.name = "start";
    start.color = kTruthColor;
    start.line = false;
    start.marker = plot::Marker::kCircle;
    start.xs = {ev.truth_enu.front().r.x()};
    start.ys = {ev.truth_enu.front().r.y()};
    s.push_back(start);
  }
  plot::PlotOptions o;
  o.equal_aspect = true;
  o.height = 800;
  out.emplace_back("overhead.png", plot::RenderLinePlotPng("Overhead view: antenna, truth and estimates" +
                                                               std::string(ev.options.align ? " (aligned)" : ""),
                                                           "east (m)", "north (m)", s, o));

}

// error_vs_distance.png: the error from the start vs travelled distance (vs time for a static truth)
void ErrorVsDistancePlot(const Evaluation& ev, double t_ref, Plots* plots) {
  using plot::Series;
  Plots& out = *plots;
  std::vector<Series> s;
  for (size_t i = 0; i < ev.methods.size(); ++i) {
    const MethodResult& m = ev.methods[i];
    const auto& ms = m.match.samples;
    Series e;
    e.name = m.label;
    e.color = plot::PaletteColor(static_cast<int>(i));
    for (size_t k = 0; k < ms.size(); ++k) {
      if (k > 0 && ms[k].truth_index != ms[k - 1].truth_index + 1) e.xs.push_back(kNaN), e.ys.push_back(kNaN);
      e.xs.push_back(ev.truth.is_static() ? ms[k].t_s - t_ref : ms[k].distance_m - ms.front().distance_m);
      e.ys.push_back(m.drift_from_start_m[k]);
    }
    s.push_back(e);
  }
  plot::PlotOptions o;
  o.y_from_zero = true;
  o.x_from_zero = true;
  if (ev.truth.is_static())
    out.emplace_back("error_vs_distance.png",
                     plot::RenderLinePlotPng("Displacement from the first epoch (static truth)", TimeAxisLabel(t_ref),
                                             "|displacement| (m)", s, o));
  else
    out.emplace_back("error_vs_distance.png",
                     plot::RenderLinePlotPng("Position error from the start vs travelled distance",
                                             "travelled distance of the truth (m)",
                                             "|error - error at start| (m)", s, o));

}

// segment_drift.png: the drift of every segment (a note when there is none)
void SegmentDriftPlot(const Evaluation& ev, Plots* plots, std::vector<std::string>* notes) {
  using plot::Series;
  Plots& out = *plots;
  std::vector<Series> s;
  const plot::Marker markers[] = {plot::Marker::kCircle, plot::Marker::kSquare, plot::Marker::kTriangle,
                                  plot::Marker::kCross};
  size_t total = 0;
  for (size_t i = 0; i < ev.methods.size(); ++i) {
    for (size_t j = 0; j < ev.options.segment_lengths_m.size(); ++j) {
      const double L = ev.options.segment_lengths_m[j];
      Series e;
      e.name = ev.methods[i].label + ", " + plot::FormatTick(L, L == std::floor(L) ? 1.0 : 0.1) + " m";
      e.color = plot::PaletteColor(static_cast<int>(i));
      e.marker = markers[j % 4];
      e.line_width = 1;
      for (const auto& seg : ev.methods[i].segments)
        if (seg.length_m == L) e.xs.push_back(seg.start_distance_m), e.ys.push_back(seg.error_m);
      total += e.xs.size();
      s.push_back(e);
    }
  }
  if (ev.truth.is_static()) {
    notes->push_back("segment_drift.png not written: the truth is a static point, so there are no segments");
  } else if (total == 0) {
    notes->push_back("segment_drift.png not written: no complete segment (the matched truth is shorter than "
                     "the shortest segment length)");
  } else {
    plot::PlotOptions o;
    o.y_from_zero = true;
    out.emplace_back("segment_drift.png",
                     plot::RenderLinePlotPng("Drift per segment (error of the estimated displacement)",
                                             "segment start: travelled distance of the truth (m)",
                                             "drift at the segment end (m)", s, o));
  }

}

// satellites.png: the satellites used vs time (a note for the folders without satellites.csv)
void SatellitesPlot(const Evaluation& ev, double t_ref, Plots* plots, std::vector<std::string>* notes) {
  using plot::Series;
  Plots& out = *plots;
  std::vector<Series> s;
  std::string missing;
  for (size_t i = 0; i < ev.methods.size(); ++i) {
    const MethodResult& m = ev.methods[i];
    if (!m.has_satellites) {
      missing += (missing.empty() ? "" : ", ") + m.dir;
      continue;
    }
    Series e;
    e.name = m.label;
    e.color = plot::PaletteColor(static_cast<int>(i));
    for (size_t k = 0; k < m.satellites.size(); ++k) {
      if (k > 0 && m.satellites[k].t_s - m.satellites[k - 1].t_s > ev.options.max_gap_s)
        e.xs.push_back(kNaN), e.ys.push_back(kNaN);
      e.xs.push_back(m.satellites[k].t_s - t_ref);
      e.ys.push_back(m.satellites[k].satellites);
    }
    s.push_back(e);
  }
  if (s.empty()) {
    notes->push_back("satellites.png not written: no estimate folder has satellites.csv");
  } else {
    if (!missing.empty()) notes->push_back("satellites.png: no satellites.csv in " + missing);
    plot::PlotOptions o;
    o.y_from_zero = true;
    out.emplace_back("satellites.png", plot::RenderLinePlotPng("Satellites used by the estimator",
                                                               TimeAxisLabel(t_ref), "satellites", s, o));
  }

}

}  // namespace

std::vector<std::pair<std::string, std::string>> RenderEvaluationPlots(const Evaluation& ev,
                                                                       std::vector<std::string>* notes) {
  Plots out;
  const double t_ref = TimeReference(ev);
  OverheadPlot(ev, &out);
  ErrorVsDistancePlot(ev, t_ref, &out);
  SegmentDriftPlot(ev, &out, notes);
  SatellitesPlot(ev, t_ref, &out, notes);
  return out;
}

// ---------------------------------------------------------------- metrics.json

namespace {

using Json = nlohmann::ordered_json;

Json Finite(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json StatsJson(const Stats& s) {
  return Json{{"count", s.count},        {"rmse", Finite(s.rmse)}, {"mean", Finite(s.mean)},
              {"median", Finite(s.median)}, {"std", Finite(s.std)},   {"min", Finite(s.min)},
              {"max", Finite(s.max)}};
}

// Adds the drift figures of one length to `j`.
void AddDriftStats(const Stats& m, const Stats& pct, Json* j) {
  (*j)["count"] = m.count;
  (*j)["mean_m"] = Finite(m.mean);
  (*j)["median_m"] = Finite(m.median);
  (*j)["max_m"] = Finite(m.max);
  (*j)["mean_pct"] = Finite(pct.mean);
  (*j)["median_pct"] = Finite(pct.median);
  (*j)["max_pct"] = Finite(pct.max);
}

Json MethodJson(const Evaluation& ev, const MethodResult& m) {
  const auto& ms = m.match.samples;
  Json j;
  j["method"] = m.method;
  j["label"] = m.label;
  j["estimate_dir"] = m.dir;
  j["epochs"] = m.epochs;
  j["trajectory_tum_poses"] = m.has_trajectory_tum ? Json(m.trajectory_tum_poses) : Json(nullptr);
  j["interpolation"] = m.interpolation;
  if (m.format != "folder" && !m.format.empty()) {  // a trajectory file (trajectory_file.h)
    j["format"] = m.format;
    j["points"] = m.point_note;
  }
  j["matching"] = Json{{"matched_samples", ms.size()},
                       {"truth_samples_outside_estimate_span", m.match.outside_span},
                       {"truth_samples_in_estimate_gaps", m.match.in_gap},
                       {"first_t_s", ms.front().t_s},
                       {"last_t_s", ms.back().t_s},
                       {"duration_s", ms.back().t_s - ms.front().t_s},
                       {"truth_distance_m", m.truth_distance_m}};
  Json a{{"applied", m.aligned}};
  if (m.aligned) {
    Json C = Json::array();
    for (int r = 0; r < 3; ++r) C.push_back(Json::array({m.alignment.C(r, 0), m.alignment.C(r, 1), m.alignment.C(r, 2)}));
    a["C"] = C;
    a["r_m"] = Vec(m.alignment.r);
    a["definition"] = "est_aligned = C est + r (SE(3) Umeyama, least squares over the matched samples)";
  }
  j["alignment"] = a;
  j["ape_m"] = StatsJson(m.ape);
  j["ape_horizontal_m"] = StatsJson(m.ape_h);
  Json rpe_t = StatsJson(m.rpe_time);
  rpe_t["delta_s"] = ev.options.rpe_delta_s;
  Json rpe_d = StatsJson(m.rpe_distance);
  rpe_d["delta_m"] = ev.options.rpe_delta_m;
  if (ev.truth.is_static()) rpe_d["note"] = "not applicable: static truth";
  j["rpe_m"] = Json{{"by_time", rpe_t}, {"by_distance", rpe_d}};

  // per segment length: the 3-D and horizontal statistics
  auto per_length_json = [](const std::vector<DriftSummary>& drift) {
    Json out = Json::array();
    for (const auto& d : drift) {
      Json x, h;
      x["length_m"] = d.length_m;
      AddDriftStats(d.m, d.pct, &x);
      AddDriftStats(d.h_m, d.h_pct, &h);
      x["horizontal"] = h;
      out.push_back(x);
    }
    return out;
  };
  const Json per_length = per_length_json(m.drift);
  Json segs = Json::array();
  for (const auto& s : m.segments)
    segs.push_back(Json{{"length_m", s.length_m},
                        {"start_t_s", s.start_t_s},
                        {"start_rel_s", s.start_t_s - ms.front().t_s},
                        {"end_t_s", s.end_t_s},
                        {"start_distance_m", s.start_distance_m},
                        {"travelled_m", s.travelled_m},
                        {"error_m", s.error_m},
                        {"error_pct", s.error_pct},
                        {"error_horizontal_m", s.error_h_m},
                        {"error_horizontal_pct", s.error_h_pct},
                        {"error_enu_m", Vec(s.error)},
                        {"spans_gap", s.spans_gap}});
  Json drift{{"per_length", per_length}, {"segments", segs}};
  if (ev.truth.is_static()) drift["note"] = "not applicable: static truth";
  j["drift"] = drift;
  if (!m.vehicle_drift.empty()) {
    j["vehicle_drift"] = Json{{"per_length", per_length_json(m.vehicle_drift)},
                              {"note", "the same segments at the vehicle origin (T_gv's translation) against the "
                                       "truth's vehicle frame: a lever-arm error shows here, not at the antenna"}};
  }
  j["drift_from_start_m"] = Json{{"final", m.drift_from_start_final_m},
                                 {"max", m.drift_from_start_max_m},
                                 {"final_pct_of_distance", m.truth_distance_m > 0
                                                               ? Finite(100.0 * m.drift_from_start_final_m /
                                                                        m.truth_distance_m)
                                                               : Json(nullptr)}};
  if (ev.truth.is_static())
    j["static"] = Json{{"displacement_from_first_epoch_m",
                        Json{{"final", m.static_final_m}, {"max", m.static_max_m}, {"rms", m.static_rms_m}}},
                       {"horizontal_displacement_from_first_epoch_m",
                        Json{{"final", m.static_final_h_m}, {"max", m.static_max_h_m}, {"rms", m.static_rms_h_m}}}};
  if (m.has_satellites) {
    std::vector<double> n;
    for (const auto& s : m.satellites) n.push_back(s.satellites);
    const Stats st = ComputeStats(n);
    j["satellites"] = Json{{"epochs", st.count},
                           {"median", Finite(st.median)},
                           {"mean", Finite(st.mean)},
                           {"min", Finite(st.min)},
                           {"max", Finite(st.max)}};
  } else {
    j["satellites"] = nullptr;
  }
  return j;
}

}  // namespace

std::string MetricsJson(const Evaluation& ev, const std::vector<std::string>& plots,
                        const std::vector<std::string>& plot_notes) {
  Json j;
  j["tool"] = "gvo evaluate";
  j["software_version"] = GVO_VERSION;
  Json truth{{"path", ev.truth.path},
             {"format", TruthFormatName(ev.truth.format)},
             {"samples", ev.truth.antenna.size()}};
  if (ev.truth.format == TruthFormat::kDataset || ev.truth.along_track)
    truth["lever_arm_r_rv_inv_m"] = Vec(ev.truth.r_rv_inv);
  if (!ev.truth.is_static())
    truth["gps_time_span_s"] = Json::array({ev.truth_enu.front().t_s, ev.truth_enu.back().t_s});
  truth["travelled_distance_m"] = ev.truth_distance_m.back();
  truth["note"] = ev.truth.note;
  Json dirs = Json::array();
  for (const auto& m : ev.methods) dirs.push_back(m.dir);
  j["inputs"] = Json{{"truth", truth}, {"estimates", dirs}};
  const gnss::Geodetic& o = ev.frame.origin();
  j["enu_origin"] = Json{{"lat_deg", gnss::RadToDeg(o.lat_rad)},
                         {"lon_deg", gnss::RadToDeg(o.lon_rad)},
                         {"h_m", o.h_m},
                         {"ecef_m", Vec(ev.frame.r_origin_ecef())},
                         {"definition", "local ENU (x east, y north, z up) at the first truth sample (antenna)"}};
  j["parameters"] = Json{{"segment_lengths_m", ev.options.segment_lengths_m},
                         {"segment_spacing_m", ev.options.segment_spacing_m},
                         {"segment_offset_m", ev.options.segment_offset_m},
                         {"align", ev.options.align},
                         {"max_gap_s", ev.options.max_gap_s},
                         {"rpe_delta_s", ev.options.rpe_delta_s},
                         {"rpe_delta_m", ev.options.rpe_delta_m},
                         {"interpolation",
                          "per method (methods[].interpolation), to the truth time stamps: 'wnoa' = the "
                          "estimator's continuous-time trajectory, the WNOA posterior mean on SE(3) between "
                          "consecutive states (trajectory.tum poses, states.csv velocities), antenna = T_gv(t) "
                          "r_rv_inv; 'linear' = antenna_ecef.csv linear in position; 'none' = static truth"},
                         {"time_reference_gps_s", TimeReference(ev)}};
  j["notes"] = ev.notes;
  Json methods = Json::array();
  for (const auto& m : ev.methods) methods.push_back(MethodJson(ev, m));
  j["methods"] = methods;
  j["plots"] = Json{{"written", plots}, {"notes", plot_notes}};
  return j.dump(2) + "\n";
}

void WriteEvaluation(const std::string& out_dir, const Evaluation& ev) {
  // everything in memory first: a failure below writes nothing
  std::vector<std::string> notes, names;
  const auto pngs = RenderEvaluationPlots(ev, &notes);
  for (const auto& p : pngs) names.push_back(p.first);
  const std::string json = MetricsJson(ev, names, notes);

  std::error_code ec;
  if (out_dir.empty()) throw InputError("--out: expected a folder");
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
    throw InputError(out_dir + ": exists and is not a folder; expected an output folder for --out");
  MakeDirectories(out_dir);
  const fs::path d(out_dir);
  for (const char* name : kPlotNames)
    if (std::find(names.begin(), names.end(), name) == names.end()) fs::remove(d / name, ec);  // stale
  for (const auto& p : pngs) WriteFileAtomically((d / p.first).string(), p.second);
  WriteFileAtomically((d / "metrics.json").string(), json);
}

}  // namespace gvo::tools
