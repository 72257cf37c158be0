#include "tools/image_quality/image_stats_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "sensors/common/atomic_file.h"
#include "tools/dataset/dataset.h"
#include "tools/eval/plot.h"

namespace gvo::tools {

namespace {

using Json = nlohmann::ordered_json;

// A number, or null when it is not finite.
Json Num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json DistJson(const Distribution& d) {
  return {{"count", d.count}, {"mean", Num(d.mean)},     {"median", Num(d.median)}, {"p10", Num(d.p10)},
          {"p90", Num(d.p90)}, {"min", Num(d.min)}, {"max", Num(d.max)}};
}

std::string Fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string Row(const std::string& name, const Distribution& d, int decimals, const std::string& unit) {
  return "| " + name + " | " + Fmt(d.median, decimals) + " | " + Fmt(d.p10, decimals) + " | " + Fmt(d.p90, decimals) +
         " | " + unit + " |\n";
}

}  // namespace

Json ImageStatsJson(const ImageStats& s) {
  Json survival = Json::object();
  for (size_t l = 0; l < kSurvivalLags.size(); ++l)
    survival[std::to_string(kSurvivalLags[l])] = {{"share", Num(s.survival[l])}, {"tracks", s.survival_started[l]}};
  Json hist = Json::array();
  for (double v : s.grey_histogram) hist.push_back(v);
  Json vig = Json::array();
  for (double v : s.vignetting) vig.push_back(Num(v));
  const ImageStatsOptions& o = s.options;
  return {
      {"tool", "gvo image-stats"},
      {"folder", s.folder},
      {"layout", s.layout},
      {"image", {{"width_px", s.width_px}, {"height_px", s.height_px}}},
      {"frames", {{"total", s.frames_total}, {"scored", s.frames_scored}, {"interval_s", Num(s.frame_interval_s)}}},
      {"options",
       {{"stride", o.stride}, {"max_frames", o.max_frames}, {"grid", {o.grid_cols, o.grid_rows}},
        {"gftt_max", o.gftt_max}, {"orb_max", o.orb_max}, {"cohort_every_frames", o.cohort_every_frames}}},
      {"photometry",
       {{"grey_mean", DistJson(s.grey_mean)},
        {"dark_share", DistJson(s.dark_share)},
        {"bright_share", DistJson(s.bright_share)},
        {"noise_sigma", DistJson(s.noise_sigma)},
        {"sharpness", DistJson(s.sharpness)},
        {"exposure_change", DistJson(s.exposure_change)},
        {"vignetting", vig},
        {"grey_histogram", hist}}},
      {"features",
       {{"gftt", DistJson(s.gftt_count)},
        {"orb", DistJson(s.orb_count)},
        {"cell_coverage", DistJson(s.cell_coverage)},
        {"corner_strength", DistJson(s.corner_strength)}}},
      {"tracking",
       {{"survival", survival},
        {"survival_1_by_half", {{"upper", Num(s.survival_by_half[0])}, {"lower", Num(s.survival_by_half[1])}}},
        {"fb_error_px", DistJson(s.fb_error_px)},
        {"flow_px", DistJson(s.flow_px)},
        {"motion_source", s.motion_source},
        {"speed_mps", DistJson(s.speed_mps)},
        {"flow_per_m", DistJson(s.flow_per_m)}}},
      {"stereo",
       {{"match_rate", DistJson(s.stereo_match_rate)},
        {"disparity_px", DistJson(s.disparity_px)},
        {"ncc", DistJson(s.stereo_ncc)}}},
      {"vo",
       {{"ok_share", Num(s.vo_ok_share)},
        {"keyframe_share", Num(s.vo_keyframe_share)},
        {"scale", Num(s.vo_scale)},
        {"inlier_ratio", DistJson(s.vo_inlier_ratio)},
        {"reprojection_px", DistJson(s.vo_reprojection_px)}}},
      {"notes", s.notes},
  };
}

std::string ImageStatsMarkdown(const ImageStats& s, const std::vector<std::string>& plots) {
  std::ostringstream md;
  md << "# gvo image-stats: " << s.folder << "\n\n"
     << "Layout " << s.layout << ", " << s.width_px << "x" << s.height_px << " px, " << s.frames_scored << " of "
     << s.frames_total << " frames scored (stride " << s.options.stride << "), " << Fmt(s.frame_interval_s, 3)
     << " s between scored frames. Left camera; definitions in docs/image_stats.md.\n\n"
     << "| figure | median | p10 | p90 | unit |\n|---|---:|---:|---:|---|\n"
     << Row("grey mean", s.grey_mean, 1, "grey level")
     << Row("share at or below 2", s.dark_share, 4, "share of pixels")
     << Row("share at or above 253", s.bright_share, 4, "share of pixels")
     << Row("noise sigma (Immerkaer)", s.noise_sigma, 2, "grey level")
     << Row("sharpness (Laplacian variance)", s.sharpness, 0, "grey level^2")
     << Row("exposure change", s.exposure_change, 4, "log mean grey per frame")
     << Row("GFTT corners", s.gftt_count, 0, "per image") << Row("ORB keypoints", s.orb_count, 0, "per image")
     << Row("grid cells with a corner", s.cell_coverage, 3, "share")
     << Row("corner strength", s.corner_strength, 5, "min eigenvalue")
     << Row("KLT forward-backward error", s.fb_error_px, 3, "px") << Row("flow", s.flow_px, 2, "px per frame")
     << Row("speed (" + (s.motion_source.empty() ? std::string("no poses") : s.motion_source) + ")", s.speed_mps, 2, "m/s")
     << Row("flow per metre travelled", s.flow_per_m, 1, "px per m")
     << Row("stereo match rate", s.stereo_match_rate, 3, "share of corners")
     << Row("disparity", s.disparity_px, 1, "px")
     << Row("stereo NCC peak", s.stereo_ncc, 3, "correlation")
     << Row("VO inlier ratio (inliers / tracked)", s.vo_inlier_ratio, 3, "share")
     << Row("VO reprojection error (inliers' median)", s.vo_reprojection_px, 3, "px") << "\n";
  md << "VO (default options) tracks " << Fmt(100.0 * s.vo_ok_share, 1) << " % of the frames after the first; "
     << Fmt(100.0 * s.vo_keyframe_share, 1) << " % are keyframes; its path is " << Fmt(s.vo_scale, 4)
     << " times the reference's (" << (s.motion_source.empty() ? std::string("no poses") : s.motion_source) << ").\n\n";
  md << "Track survival (KLT with the forward-backward check):\n\n| frames | share | tracks started |\n|---:|---:|---:|\n";
  for (size_t l = 0; l < kSurvivalLags.size(); ++l)
    md << "| " << kSurvivalLags[l] << " | " << Fmt(s.survival[l], 3) << " | " << s.survival_started[l] << " |\n";
  md << "\nAlive after one frame, by where the track started: the upper half of the image " << Fmt(s.survival_by_half[0], 3)
     << ", the lower half " << Fmt(s.survival_by_half[1], 3) << ".\n";
  md << "\nVignetting (mean grey per ring of the normalised radius over the centre ring's):";
  for (double v : s.vignetting) md << " " << Fmt(v, 3);
  md << "\n";
  if (!s.notes.empty()) {
    md << "\nNotes:\n\n";
    for (const auto& n : s.notes) md << "- " << n << "\n";
  }
  if (!plots.empty()) {
    md << "\n";
    for (const auto& p : plots) md << "![" << p << "](" << p << ")\n";
  }
  return md.str();
}

std::vector<std::pair<std::string, std::string>> RenderImageStatsPlots(const ImageStats& s) {
  std::vector<std::pair<std::string, std::string>> out;
  plot::Series grey;
  grey.color = plot::PaletteColor(0);
  for (size_t k = 0; k < 256; ++k) grey.xs.push_back(static_cast<double>(k)), grey.ys.push_back(s.grey_histogram[k]);
  plot::PlotOptions po;
  po.width = 900;
  po.height = 550;
  po.y_from_zero = true;
  out.emplace_back("grey.png", plot::RenderLinePlotPng("Grey-level histogram (left, all scored frames)", "grey level",
                                                       "share of pixels", {grey}, po));
  out.emplace_back("flow.png", plot::RenderHistogramPng("KLT flow of one-frame tracks", "flow (px per frame)",
                                                        s.flow_values_px, 0.0, 50.0, 0.5));
  out.emplace_back("disparity.png", plot::RenderHistogramPng("Stereo disparities of the matched corners",
                                                             "disparity (px)", s.disparity_values_px, 0.0, 200.0, 2.0));
  std::vector<double> log_strength;
  for (double v : s.corner_strength_values)
    if (v > 0) log_strength.push_back(std::log10(v));
  out.emplace_back("corner_strength.png", plot::RenderHistogramPng("GFTT corner strength", "log10(min eigenvalue)",
                                                                   log_strength, -4.0, 2.0, 0.1));
  return out;
}

void WriteImageStats(const std::string& out_dir, const ImageStats& s) {
  const auto plots = RenderImageStatsPlots(s);
  std::vector<std::string> names;
  for (const auto& p : plots) names.push_back(p.first);
  DatasetStaging stage(out_dir, {"stats.json"});
  for (const auto& [name, bytes] : plots) WriteFileAtomically(stage.PathOf(name), bytes);
  WriteFileAtomically(stage.PathOf("stats.md"), ImageStatsMarkdown(s, names));
  WriteFileAtomically(stage.PathOf("stats.json"), ImageStatsJson(s).dump(2) + "\n");
  stage.Commit();
}

}  // namespace gvo::tools
