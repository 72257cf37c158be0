#include "tools/image_quality/image_compare.h"

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "sensors/common/error.h"

namespace gvo::tools {

namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Stat {
  const char* name;
  const char* unit;
  double scale;
  std::function<double(const json&)> get;
};

std::function<double(const json&)> At(const std::string& path) {
  return [path](const json& j) { return JsonNumberAt(j, path); };
}

const std::vector<Stat>& Stats() {
  static const std::vector<Stat> k = {
      {"grey mean", "grey level", 1.0, At("photometry.grey_mean.median")},
      {"pixels at or above 253", "%", 100.0, At("photometry.bright_share.median")},
      {"pixels at or below 2", "%", 100.0, At("photometry.dark_share.median")},
      {"noise sigma (Immerkaer)", "grey level", 1.0, At("photometry.noise_sigma.median")},
      {"sharpness (Laplacian variance)", "grey level^2", 1.0, At("photometry.sharpness.median")},
      {"exposure change, p90 - p10", "log grey per frame", 1.0,
       [](const json& j) {
         return JsonNumberAt(j, "photometry.exposure_change.p90") - JsonNumberAt(j, "photometry.exposure_change.p10");
       }},
      {"outer ring over the centre's", "", 1.0,
       [](const json& j) {
         const auto v = j.find("photometry");
         if (v == j.end() || !v->contains("vignetting") || !(*v)["vignetting"].is_array() ||
             (*v)["vignetting"].empty() || !(*v)["vignetting"].back().is_number())
           return kNaN;
         return (*v)["vignetting"].back().get<double>();
       }},
      {"GFTT corners", "per image", 1.0, At("features.gftt.median")},
      {"ORB keypoints", "per image", 1.0, At("features.orb.median")},
      {"grid cells with a corner", "%", 100.0, At("features.cell_coverage.median")},
      {"corner strength", "min eigenvalue", 1.0, At("features.corner_strength.median")},
      {"tracks alive after 1 frame", "%", 100.0, At("tracking.survival.1.share")},
      {"tracks alive after 2 frames", "%", 100.0, At("tracking.survival.2.share")},
      {"tracks alive after 5 frames", "%", 100.0, At("tracking.survival.5.share")},
      {"tracks alive after 10 frames", "%", 100.0, At("tracking.survival.10.share")},
      {"tracks alive after 1 frame, upper half", "%", 100.0, At("tracking.survival_1_by_half.upper")},
      {"tracks alive after 1 frame, lower half", "%", 100.0, At("tracking.survival_1_by_half.lower")},
      {"KLT forward-backward error", "px", 1.0, At("tracking.fb_error_px.median")},
      {"flow", "px per frame", 1.0, At("tracking.flow_px.median")},
      {"flow per metre travelled", "px per m", 1.0, At("tracking.flow_per_m.median")},
      {"stereo match rate", "%", 100.0, At("stereo.match_rate.median")},
      {"disparity", "px", 1.0, At("stereo.disparity_px.median")},
      {"stereo NCC peak", "", 1.0, At("stereo.ncc.median")},
      {"VO frames tracked", "%", 100.0, At("vo.ok_share")},
      {"VO keyframes", "%", 100.0, At("vo.keyframe_share")},
      {"VO inlier ratio", "%", 100.0, At("vo.inlier_ratio.median")},
      {"VO reprojection error", "px", 1.0, At("vo.reprojection_px.median")},
      {"VO scale (path over the reference's)", "", 1.0, At("vo.scale")},
  };
  return k;
}

void CheckStats(const json& doc, const std::string& what) {
  const auto tool = doc.is_object() ? doc.find("tool") : doc.end();
  if (!doc.is_object() || tool == doc.end() || !tool->is_string() || tool->get<std::string>() != "gvo image-stats")
    throw InputError(what + ": expected a stats.json written by gvo image-stats (no \"tool\": \"gvo image-stats\")");
}

}  // namespace

ImageCompare CompareImageStats(const json& real, const std::vector<json>& sims, double tolerance,
                               const std::string& real_what, const std::vector<std::string>& sim_what) {
  if (sims.empty()) throw InputError("image-compare: expected at least one simulated stats.json");
  if (!(tolerance > 0.0 && tolerance < 10.0)) throw InputError("--tolerance: expected a fraction in (0, 10)");
  CheckStats(real, real_what);
  for (size_t i = 0; i < sims.size(); ++i)
    CheckStats(sims[i], i < sim_what.size() ? sim_what[i] : "run " + std::to_string(i + 1));
  ImageCompare c;
  c.tolerance = tolerance;
  for (const Stat& st : Stats()) {
    std::vector<double> per_run;
    for (const json& s : sims) per_run.push_back(st.scale * st.get(s));
    const CompareRow r = MakeCompareRow(st.name, st.unit, st.scale * st.get(real), per_run, tolerance);
    if (!std::isfinite(r.real) && r.sims.empty()) continue;
    c.compared += r.compared;
    c.within += r.within;
    c.rows.push_back(r);
  }
  return c;
}

std::string ImageCompareMarkdown(const ImageCompare& c, const std::string& real_name,
                                 const std::vector<std::string>& sim_names) {
  std::ostringstream md;
  md << "# Simulated against real: image statistics\n\n";
  md << "- real: `" << real_name << "`\n";
  md << "- simulated (" << sim_names.size() << " runs):";
  for (const auto& n : sim_names) md << " `" << n << "`";
  md << "\n- the simulated column is the runs' mean (least-largest); the difference is (mean - real) / real; "
        "definitions in docs/image_stats.md\n\n";
  md << CompareRowsMarkdown(c.rows, c.tolerance);
  return md.str();
}

std::string ImageCompareJson(const ImageCompare& c, const std::string& real_name,
                             const std::vector<std::string>& sim_names) {
  json j;
  j["tool"] = "gvo image-compare";
  j["real"] = real_name;
  j["sims"] = sim_names;
  j["tolerance"] = c.tolerance;
  j["compared"] = c.compared;
  j["within"] = c.within;
  j["statistics"] = CompareRowsJson(c.rows);
  return j.dump(2) + "\n";
}

}  // namespace gvo::tools
