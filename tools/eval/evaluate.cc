#include "tools/eval/evaluate.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "tools/io/csv.h"
#include "tools/eval/report.h"

namespace gvo::tools {

namespace fs = std::filesystem;

// The travel after which the vehicle drift is scored (MethodResult::vehicle_drift).
constexpr double kVehicleSettle_m = 5.0;

void EvaluateOptions::Check(Checker c) const {
  c.Require("segment_lengths_m", !segment_lengths_m.empty(), "expected at least one length");
  for (size_t i = 0; i < segment_lengths_m.size(); ++i)
    c.Range("segment_lengths_m[" + std::to_string(i) + "]", segment_lengths_m[i], "(0, 1e6]");
  c.Require("segment_lengths_m",
            std::set<double>(segment_lengths_m.begin(), segment_lengths_m.end()).size() == segment_lengths_m.size(),
            "a length is given twice");
  c.Range("segment_spacing_m", segment_spacing_m, "[0.1, 1e6]");
  c.Range("segment_offset_m", segment_offset_m, "[0, 1e6]");
  c.Range("vo_align_m", vo_align_m, "[1, 1e4]");
  // not scenario keys
  c.Range("max_gap_s", max_gap_s, "(0, 3600]");
  c.Range("rpe_delta_s", rpe_delta_s, "(0, 1e5]");
  c.Range("rpe_delta_m", rpe_delta_m, "(0, 1e6]");
}

bool EvaluateOptions::IsValid(std::string* why) const { return IsValidBy(*this, "evaluation", why); }

namespace {

// Pairs the estimate with the truth: every epoch with the static point, or the estimate
// carried to the truth time stamps (along its WNOA trajectory where it has one).
void PairWithTruth(const Evaluation& ev, const Truth& truth, const EstimateFolder& e, const EvaluateOptions& opt,
                   MethodResult* out) {
  MethodResult& r = *out;
  r.interpolation = truth.is_static() ? "none" : e.has_states ? "wnoa" : "linear";
  if (truth.is_static()) {
    for (size_t k = 0; k < r.est_enu.size(); ++k) {
      MatchedSample m;
      m.t_s = r.est_enu[k].t_s;
      m.truth_index = k;
      m.truth = ev.truth_enu.front().r;
      m.est = r.est_enu[k].r;
      r.match.samples.push_back(m);
    }
  } else {
    Interpolator wnoa;
    if (e.has_states)
      // the vehicle pose between the states, the antenna at its lever arm, into g of the evaluation
      wnoa = [&](size_t k, double t) {
        const Eigen::Matrix4d T_gv = Se3Inverse(est::InterpolateWnoa(e.states[k], e.states[k + 1], t).T_vg);
        const Eigen::Vector3d antenna = T_gv.topLeftCorner<3, 3>() * e.r_rv_inv + T_gv.topRightCorner<3, 1>();
        return ev.frame.EnuFromEcef(e.frame.EcefFromEnu(antenna));
      };
    // a vehicle-origin trajectory file is scored against the truth's vehicle origin
    const std::vector<TimedPoint>& truth_points = e.vehicle_point ? ev.truth_vehicle_enu : ev.truth_enu;
    r.match = InterpolateToTruth(truth_points, ev.truth_distance_m, r.est_enu, opt.max_gap_s, wnoa);
  }
}

// An estimate in a frame of its own (VO) starts aligned: its heading over the first vo_align_m
// of truth and its first position; its segments are aligned one by one later.
void AlignLocalFrame(const EstimateFolder& e, const EvaluateOptions& opt, MethodResult* out, Evaluation* ev) {
  MethodResult& r = *out;
  std::vector<MatchedSample>& ms = r.match.samples;
  size_t i1 = 0;
  while (i1 + 1 < ms.size() && ms[i1].distance_m - ms.front().distance_m < opt.vo_align_m) ++i1;
  double yaw = 0.0;
  if (!YawAlignment(ms, 0, i1, &yaw))
    throw InputError(e.dir + ": VO: cannot align its heading over the first " + FormatFixed(opt.vo_align_m, 1) +
                     " m of truth (too few samples or too short)");
  r.alignment.C = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.alignment.r = ms.front().truth - r.alignment.C * ms.front().est;
  r.aligned = true;
  for (auto& m : ms) m.est = r.alignment.Apply(m.est);
  for (auto& p : r.est_enu) p.r = r.alignment.Apply(p.r);
  ev->notes.push_back(r.label + ": in a frame of its own; heading aligned over the first " +
                     FormatFixed(opt.vo_align_m, 1) + " m, each drift segment over the " +
                     FormatFixed(opt.vo_align_m, 1) + " m before it");

}

// --align: the SE(3) alignment of the estimate onto the truth (Umeyama).
void AlignSe3(const Truth& truth, const EstimateFolder& e, MethodResult* out) {
  MethodResult& r = *out;
  std::vector<MatchedSample>& ms = r.match.samples;
  std::string why;
  if (truth.is_static())
    throw InputError("--align: the truth " + truth.path + " is a static point; an SE(3) alignment is not defined");
  std::vector<Eigen::Vector3d> src, dst;
  for (const auto& m : ms) src.push_back(m.est), dst.push_back(m.truth);
  if (!UmeyamaAlignment(src, dst, false, &r.alignment, &why))
    throw InputError("--align: " + e.dir + ": cannot align the estimate to the truth: " + why);
  r.aligned = true;
  for (auto& m : ms) m.est = r.alignment.Apply(m.est);
  for (auto& p : r.est_enu) p.r = r.alignment.Apply(p.r);

}

// The drift of the vehicle origin: the translation of T_gv, at the states and between them.
std::vector<DriftSummary> VehicleDrift(const Evaluation& ev, const EstimateFolder& e, const EvaluateOptions& opt,
                                       const MethodResult& r) {
  auto vehicle_enu = [&](const Eigen::Matrix4d& T_vg) {
    return ev.frame.EnuFromEcef(e.frame.EcefFromEnu(Se3Inverse(T_vg).topRightCorner<3, 1>()));
  };
  std::vector<TimedPoint> est_vehicle;
  for (size_t k = 0; k < e.states.size() && k < r.est_enu.size(); ++k)
    est_vehicle.push_back({r.est_enu[k].t_s, vehicle_enu(e.states[k].T_vg)});
  const Interpolator between = [&](size_t k, double t) {
    return vehicle_enu(est::InterpolateWnoa(e.states[k], e.states[k + 1], t).T_vg);
  };
  const MatchResult mv =
      InterpolateToTruth(ev.truth_vehicle_enu, ev.truth_distance_m, est_vehicle, opt.max_gap_s, between);
  // a vehicle at rest has no observable heading: its segments start once it has moved
  return SummariseSegments(ComputeSegments(mv.samples, opt.segment_lengths_m, opt.segment_spacing_m,
                                           std::max(opt.segment_offset_m, kVehicleSettle_m)),
                           opt.segment_lengths_m);

}

}  // namespace

Evaluation Evaluate(const Truth& truth, const std::vector<EstimateFolder>& estimates, const EvaluateOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("gvo evaluate: " + why);
  if (estimates.empty()) throw InputError("gvo evaluate: expected at least one estimate folder (--estimate DIR)");
  if (truth.antenna.empty()) throw InputError(truth.path + ": no truth samples");

  Evaluation ev;
  ev.options = opt;
  ev.truth = truth;
  ev.frame = gnss::LocalFrame(gnss::EcefToGeodetic(truth.antenna.front().r));
  for (const auto& p : truth.antenna) ev.truth_enu.push_back({p.t_s, ev.frame.EnuFromEcef(p.r)});
  for (const auto& p : truth.vehicle) ev.truth_vehicle_enu.push_back({p.t_s, ev.frame.EnuFromEcef(p.r)});
  ev.truth_distance_m = TravelledDistance(ev.truth_enu);
  if (truth.is_static())
    ev.notes.push_back("static truth: every estimate epoch is compared with the point; drift segments and "
                       "distance-based RPE do not apply");
  if (!truth.note.empty()) ev.notes.push_back("truth: " + truth.note);

  // labels: the method, made unique by the folder name (then a counter)
  std::map<std::string, int> uses;
  for (const auto& e : estimates) ++uses[e.method];
  std::set<std::string> taken;

  for (const EstimateFolder& e : estimates) {
    MethodResult r;
    r.method = e.method;
    r.dir = e.dir;
    r.label = e.method;
    if (uses[e.method] > 1) {
      std::string leaf = fs::path(e.dir).lexically_normal().filename().string();
      if (leaf.empty()) leaf = fs::path(e.dir).lexically_normal().parent_path().filename().string();
      r.label = e.method + " [" + leaf + "]";
    }
    for (int k = 2; taken.count(r.label); ++k) r.label = e.method + " #" + std::to_string(k);
    taken.insert(r.label);
    r.epochs = e.antenna.size();
    r.format = e.format;
    r.point_note = e.point_note;
    if (e.vehicle_point && ev.truth_vehicle_enu.size() != ev.truth_enu.size())
      throw InputError(e.source + ": scored at the vehicle origin, but the truth " + truth.path + " has none");
    r.has_trajectory_tum = e.has_trajectory_tum;
    r.trajectory_tum_poses = e.trajectory_tum_poses;
    r.has_satellites = e.has_satellites;
    r.satellites = e.satellites;
    for (const auto& p : e.antenna) r.est_enu.push_back({p.t_s, e.local_frame ? p.r : ev.frame.EnuFromEcef(p.r)});

    if (e.format != "folder")
      ev.notes.push_back(r.label + ": a " + e.format + " file (" + e.source + "): " + e.point_note +
                         (truth.is_static() ? "" : "; interpolated linearly (no continuous-time trajectory)"));
    PairWithTruth(ev, truth, e, opt, &r);
    std::vector<MatchedSample>& ms = r.match.samples;
    if (ms.empty()) {
      char buf[256];
      std::snprintf(buf, sizeof(buf), " (estimate GPS seconds %.3f..%.3f, truth %.3f..%.3f)", r.est_enu.front().t_s,
                    r.est_enu.back().t_s, ev.truth_enu.front().t_s, ev.truth_enu.back().t_s);
      throw InputError((e.source.empty() ? e.dir : e.source) + ": no epoch in common with the truth " + truth.path + buf);
    }

    if (e.local_frame && !truth.is_static()) AlignLocalFrame(e, opt, &r, &ev);

    if (opt.align) AlignSe3(truth, e, &r);

    // APE
    r.ape = ComputeApe(ms, false);
    r.ape_h = ComputeApe(ms, true);

    // RPE, segments
    r.rpe_time = ComputeStats(RpeByTime(ms, opt.rpe_delta_s));
    if (!truth.is_static()) {
      r.rpe_distance = ComputeStats(RpeByDistance(ms, opt.rpe_delta_m));
      r.segments = e.local_frame
                       ? ComputeSegmentsAligned(ms, opt.segment_lengths_m, opt.segment_spacing_m, opt.vo_align_m,
                                                opt.segment_offset_m)
                       : ComputeSegments(ms, opt.segment_lengths_m, opt.segment_spacing_m, opt.segment_offset_m);
    } else {
      r.rpe_distance = ComputeStats({});
    }
    r.drift = SummariseSegments(r.segments, opt.segment_lengths_m);
    if (e.has_states && !e.local_frame && !opt.align && ev.truth_vehicle_enu.size() == ev.truth_enu.size() &&
        !truth.is_static())
      r.vehicle_drift = VehicleDrift(ev, e, opt, r);

    // drift from the start
    r.drift_from_start_m = DriftFromStart(ms);
    for (double d : r.drift_from_start_m) r.drift_from_start_max_m = std::max(r.drift_from_start_max_m, d);
    r.drift_from_start_final_m = r.drift_from_start_m.back();
    r.truth_distance_m = ms.back().distance_m - ms.front().distance_m;

    // static truth: displacement from the first epoch
    if (truth.is_static()) {
      const StaticDisplacement d = ComputeStaticDisplacement(ms);
      r.static_final_m = d.final_m;
      r.static_max_m = d.max_m;
      r.static_rms_m = d.rms_m;
      r.static_final_h_m = d.final_h_m;
      r.static_max_h_m = d.max_h_m;
      r.static_rms_h_m = d.rms_h_m;
    }
    ev.methods.push_back(std::move(r));
  }
  return ev;
}

// ---------------------------------------------------------------- the command

}  // namespace gvo::tools
