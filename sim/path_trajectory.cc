#include "sim/path_trajectory.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "sensors/common/error.h"
#include "sensors/common/lie.h"
#include "sensors/common/rng.h"

namespace gvo::sim {

void PathOptions::Check(Checker c) const {
  c.Require("waypoints", type != Type::kWaypoints || waypoints.size() >= 2, "expected at least 2 points");
  c.Range("speed_mps", speed_mps, "[0.001, 30]");  // slower has no end in a day
  c.Range("accel_mps2", accel_mps2, "[0.001, 10]");
  c.Range("turn_radius_m", turn_radius_m, "[0, 1000]");
  c.Range("start_wait_s", start_wait_s, "[0, 3600]");
  c.Range("end_wait_s", end_wait_s, "[0, 3600]");
  c.Range("duration_s", static_duration_s, "(0, 86400]");
  c.Require("poses_file", type != Type::kPosesFile || !poses_file.empty(),
            "expected a file of timed poses when path.type is poses_file");
  c.Range("max_lateral_accel_mps2", max_lateral_accel_mps2, "[0, 20]");
  const Checker w = c.Scope("weave");
  w.Range("rms_m", weave.rms_m, "[0, 5]");
  w.Range("wavelength_min_m", weave.wavelength_min_m, "[1, 100000]");
  w.Range("wavelength_max_m", weave.wavelength_max_m, "[1, 100000]");
  w.Require("wavelength_max_m", weave.wavelength_max_m >= weave.wavelength_min_m, "expected at least wavelength_min_m");
  w.Range("components", weave.components, "[1, 64]");
  const int last_interior = static_cast<int>(waypoints.size()) - 2;
  for (size_t i = 0; i < stops.size(); ++i) {
    const Checker st = c.Scope("stops[" + std::to_string(i) + "]");
    st.Require("waypoint", stops[i].waypoint >= 1 && stops[i].waypoint <= last_interior,
               "value " + std::to_string(stops[i].waypoint) + " is not an interior waypoint (1 to " +
                   std::to_string(last_interior) + ", the number of waypoints - 2)");
    st.Range("wait_s", stops[i].wait_s, "[0, 3600]");
  }
}

bool PathOptions::IsValid(std::string* why) const { return IsValidBy(*this, "path", why); }

namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d RotationFromYawPitch(double yaw, double pitch) {
  // yaw about z (from east towards north), then pitch about the new y (nose up positive)
  return So3Exp(Eigen::Vector3d(0, 0, yaw)) * So3Exp(Eigen::Vector3d(0, -pitch, 0));
}
}  // namespace

PathTrajectory::PathTrajectory(const PathOptions& opt) : opt_(opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError(why);
  if (opt.type == PathOptions::Type::kStatic) {
    duration_s_ = opt.static_duration_s;
    return;
  }
  if (opt.type == PathOptions::Type::kPosesFile) {
    ReadPosesFile();
    return;
  }
  const std::vector<double> waypoint_s = BuildPieces();
  // trapezoidal speed profile from rest to rest
  const double v = opt.speed_mps, a = opt.accel_mps2;
  if (v * v / a <= length_m_) {
    v_peak_ = v;
    t_ramp_ = v / a;
    t_cruise_ = (length_m_ - v * v / a) / v;
  } else {
    v_peak_ = std::sqrt(length_m_ * a);
    t_ramp_ = v_peak_ / a;
    t_cruise_ = 0.0;
  }
  duration_s_ = opt.start_wait_s + 2.0 * t_ramp_ + t_cruise_ + opt.end_wait_s;
  if (opt.UsesSpeedProfile()) BuildSpeedProfile(waypoint_s);
  if (opt.weave.rms_m > 0.0) BuildWeave();
}

// path.type poses_file: timed poses "t_s,x_m,y_m,z_m,yaw_deg", relative to the first.
void PathTrajectory::ReadPosesFile() {
  const PathOptions& opt = opt_;
  std::ifstream in(opt.poses_file);
  if (!in) throw InputError(opt.poses_file + ": cannot open the poses file");
  std::string line;
  int n = 0;
  double t_first = 0.0;
  while (std::getline(in, line)) {
    ++n;
    // skip blank lines, comments and a header row
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' ||
        std::isalpha(static_cast<unsigned char>(line[first])))
      continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double t, x, y, z, yaw;
    std::string rest;
    if (!(ss >> t >> x >> y >> z >> yaw) || (ss >> rest))
      throw InputError(Where(opt.poses_file, n, "expected 't_s,x_m,y_m,z_m,yaw_deg'"));
    if (!(std::fabs(t) <= 1e10) || !(std::fabs(x) <= 1e5 && std::fabs(y) <= 1e5 && std::fabs(z) <= 1e5) ||
        !(std::fabs(yaw) <= 1e6))
      throw InputError(Where(opt.poses_file, n,
                             "expected |t_s| <= 1e10, coordinates within +-100 km and |yaw_deg| <= 1e6"));
    // times are kept relative to the first pose; compare after the shift so
    // that they still increase strictly once shifted
    if (timed_.empty()) t_first = t;
    const double t_rel = t - t_first;
    if (!timed_.empty() && !(t_rel > timed_.back().first))
      throw InputError(Where(opt.poses_file, n, "times must increase"));
    if (t_rel > 86400.0) throw InputError(Where(opt.poses_file, n, "the poses must span at most 86400 s"));
    timed_.push_back({t_rel, Eigen::Vector4d(x, y, z, yaw * kPi / 180.0)});
  }
  if (timed_.size() < 2) throw InputError(opt.poses_file + ": needs at least 2 timed poses");
  duration_s_ = timed_.back().first;
}

// The waypoints as lines and fillets (pieces_, length_m_); the arc length at each waypoint.
std::vector<double> PathTrajectory::BuildPieces() {
  const PathOptions& opt = opt_;
  // corners: fillet each interior vertex with an arc tangent to both legs.
  // heights: each leg keeps its grade (rise over horizontal run) up to its
  // fillets, and a fillet climbs at a constant grade from one leg's height to
  // the next (a helix), so pitch follows the slope and height is continuous
  const auto& w = opt.waypoints;
  for (size_t i = 1; i < w.size(); ++i) {
    if ((w[i] - w[i - 1]).head<2>().norm() < 1e-6)
      throw InputError("path.waypoints: points " + std::to_string(i - 1) + " and " + std::to_string(i) +
                       " coincide in the horizontal plane");
  }
  auto grade = [&](size_t i) { return (w[i].z() - w[i - 1].z()) / (w[i] - w[i - 1]).head<2>().norm(); };
  Eigen::Vector3d cursor = w[0];  // where the next line starts
  std::vector<double> waypoint_s(w.size(), 0.0);  // arc length at each waypoint (a fillet's middle)
  double s_acc = 0.0;
  for (size_t i = 1; i < w.size(); ++i) {
    Eigen::Vector3d line_end = w[i], next_cursor = w[i];
    Piece arc;
    bool have_arc = false;
    // the signed heading change at an interior waypoint (0 at the last)
    Eigen::Vector2d d_in = Eigen::Vector2d::UnitX(), d_out = Eigen::Vector2d::UnitX();
    double turn = 0.0;
    if (i + 1 < w.size()) {
      d_in = (w[i] - w[i - 1]).head<2>().normalized();
      d_out = (w[i + 1] - w[i]).head<2>().normalized();
      turn = std::atan2(d_in.x() * d_out.y() - d_in.y() * d_out.x(), d_in.dot(d_out));
    }
    if (i + 1 < w.size() && opt.turn_radius_m > 0.0) {
      if (std::fabs(turn) > 1e-6 && std::fabs(turn) < kPi - 1e-3) {
        // the fillet may use what the previous fillet left of the incoming leg
        // and half of the outgoing leg
        const double len_in = (cursor - w[i]).head<2>().norm();
        const double len_out = (w[i + 1] - w[i]).head<2>().norm() * 0.5;
        const double t_half = std::tan(std::fabs(turn) / 2.0);
        const double r = std::min(opt.turn_radius_m, 0.95 * std::min(len_in, len_out) / t_half);
        const double off = r * t_half;
        const Eigen::Vector2d p_in = w[i].head<2>() - off * d_in;
        const Eigen::Vector2d p_out = w[i].head<2>() + off * d_out;
        const double z_in = w[i].z() - grade(i) * off;
        const double z_out = w[i].z() + grade(i + 1) * off;
        const Eigen::Vector2d left(-d_in.y(), d_in.x());
        arc.arc = true;
        arc.radius = r;
        arc.centre = p_in + (turn > 0 ? 1.0 : -1.0) * r * left;
        arc.a0 = std::atan2(p_in.y() - arc.centre.y(), p_in.x() - arc.centre.x());
        arc.sweep = turn;
        arc.z0 = z_in;
        arc.dz = z_out - z_in;
        arc.length = std::hypot(r * std::fabs(turn), arc.dz);
        line_end = Eigen::Vector3d(p_in.x(), p_in.y(), z_in);
        next_cursor = Eigen::Vector3d(p_out.x(), p_out.y(), z_out);
        have_arc = true;
      }
    }
    Piece line;
    line.p0 = cursor;
    const Eigen::Vector3d d = line_end - line.p0;
    line.length = d.norm();
    line.dir = line.length > 0 ? Eigen::Vector3d(d / line.length) : Eigen::Vector3d::UnitX();
    if (line.length > 1e-9) {
      pieces_.push_back(line);
      s_acc += line.length;
    }
    if (opt.weave.rms_m > 0.0 && i + 1 < w.size()) {
      // the weave offsets along the path's normal: a corner without a fillet would make it jump,
      // and a fillet tighter than the largest offset would fold the offset path back on itself
      const double largest_offset_m = opt.weave.rms_m * std::sqrt(2.0 * opt.weave.components);
      if (std::fabs(turn) > 1e-6 && (!have_arc || arc.radius <= largest_offset_m))
        throw InputError("path.weave: waypoint " + std::to_string(i) + " turns by " +
                         std::to_string(static_cast<int>(std::lround(std::fabs(turn) * 180.0 / kPi))) +
                         " deg with " + (have_arc ? "a fillet of " + std::to_string(arc.radius) + " m" : "no fillet") +
                         "; the weave needs every corner filleted wider than its largest offset (" +
                         std::to_string(largest_offset_m) + " m): set path.turn_radius_m, avoid reversing legs");
    }
    waypoint_s[i] = have_arc ? s_acc + 0.5 * arc.length : s_acc;
    if (have_arc) {
      pieces_.push_back(arc);
      s_acc += arc.length;
    }
    cursor = next_cursor;
  }
  double s = 0.0;
  for (auto& p : pieces_) {
    p.s0 = s;
    s += p.length;
  }
  length_m_ = s;
  return waypoint_s;
}

// path.weave: sinusoids in distance, log-spaced wavelengths, seeded.
void PathTrajectory::BuildWeave() {
  const PathOptions& opt = opt_;
  Rng rng(opt.weave.seed);
  const int n = opt.weave.components;
  const double a = opt.weave.rms_m * std::sqrt(2.0 / n);
  const double l0 = std::log(opt.weave.wavelength_min_m), l1 = std::log(opt.weave.wavelength_max_m);
  for (int i = 0; i < n; ++i) {
    WeaveComponent c;
    c.amplitude_m = a;
    // log-spaced over the band, so a seed changes the phases but not the spectrum
    c.wavenumber_rad_per_m = 2.0 * kPi / std::exp(n > 1 ? l0 + (l1 - l0) * i / (n - 1) : 0.5 * (l0 + l1));
    c.phase_rad = rng.Uniform(0.0, 2.0 * kPi);
    weave_.push_back(c);
  }
}


Eigen::Vector3d PathTrajectory::WovenPointAt(double s) const {
  Eigen::Vector3d p, tan;
  PointAt(s, &p, &tan);
  double w = 0.0;
  for (const WeaveComponent& c : weave_) w += c.amplitude_m * std::sin(c.wavenumber_rad_per_m * s + c.phase_rad);
  const Eigen::Vector2d h = tan.head<2>();
  if (h.norm() > 0.0) p.head<2>() += w * Eigen::Vector2d(-h.y(), h.x()) / h.norm();
  return p;
}

void PathTrajectory::BuildSpeedProfile(const std::vector<double>& waypoint_s) {
  // the speed limit on a grid of about 0.1 m: cruise, sqrt(a_lat r) on arcs,
  // 0 at the stops and the ends; then the largest profile under it whose
  // acceleration stays within +-accel (a forward and a backward pass)
  const double a = opt_.accel_mps2;
  const int n = std::max(2, static_cast<int>(std::ceil(length_m_ / 0.1)));
  const double ds = length_m_ / n;
  std::vector<double> v(n + 1, opt_.speed_mps);
  if (opt_.max_lateral_accel_mps2 > 0.0)
    for (const auto& p : pieces_)
      if (p.arc) {
        const double vmax = std::sqrt(opt_.max_lateral_accel_mps2 * p.radius);
        const int k0 = static_cast<int>(std::floor(p.s0 / ds)), k1 = static_cast<int>(std::ceil((p.s0 + p.length) / ds));
        for (int k = std::max(0, k0); k <= std::min(n, k1); ++k) v[k] = std::min(v[k], vmax);
      }
  std::vector<double> wait(n + 1, 0.0);
  for (const auto& st : opt_.stops) {
    const int k = std::clamp(static_cast<int>(std::lround(waypoint_s[st.waypoint] / ds)), 0, n);
    v[k] = 0.0;
    wait[k] += st.wait_s;
  }
  v[0] = v[n] = 0.0;
  for (int k = 1; k <= n; ++k) v[k] = std::min(v[k], std::sqrt(v[k - 1] * v[k - 1] + 2.0 * a * ds));
  for (int k = n - 1; k >= 0; --k) v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * a * ds));
  knots_.clear();
  double t = 0.0;
  for (int k = 0; k < n; ++k) {
    if (wait[k] > 0.0) {
      knots_.push_back({t, k * ds, 0.0, 0.0});
      t += wait[k];
    }
    const double vs = v[k] + v[k + 1];
    const double dt = vs > 1e-9 ? 2.0 * ds / vs : 2.0 * std::sqrt(ds / a);
    const double acc = vs > 1e-9 ? (v[k + 1] * v[k + 1] - v[k] * v[k]) / (2.0 * ds) : 0.0;
    knots_.push_back({t, k * ds, vs > 1e-9 ? v[k] : ds / dt, acc});
    t += dt;
  }
  knots_.push_back({t, length_m_, 0.0, 0.0});
  duration_s_ = opt_.start_wait_s + t + opt_.end_wait_s;
}

double PathTrajectory::ArcLengthAt(double t) const {
  const double a = opt_.accel_mps2;
  t -= opt_.start_wait_s;
  if (t <= 0.0) return 0.0;
  if (!knots_.empty()) {
    auto it = std::upper_bound(knots_.begin(), knots_.end(), t, [](double x, const Knot& k) { return x < k.t; });
    if (it == knots_.end()) return length_m_;
    const Knot& k = *(it - 1);
    const double tau = t - k.t;
    return std::min(it->s, k.s + k.v * tau + 0.5 * k.a * tau * tau);
  }
  if (t < t_ramp_) return 0.5 * a * t * t;
  const double s_ramp = 0.5 * a * t_ramp_ * t_ramp_;
  if (t < t_ramp_ + t_cruise_) return s_ramp + v_peak_ * (t - t_ramp_);
  const double td = t - t_ramp_ - t_cruise_;
  if (td < t_ramp_) return s_ramp + v_peak_ * t_cruise_ + v_peak_ * td - 0.5 * a * td * td;
  return length_m_;
}

void PathTrajectory::PointAt(double s, Eigen::Vector3d* p, Eigen::Vector3d* tangent) const {
  s = std::clamp(s, 0.0, length_m_);
  const Piece* pc = &pieces_.back();
  for (const auto& q : pieces_) {
    if (s <= q.s0 + q.length) {
      pc = &q;
      break;
    }
  }
  const double ds = std::clamp(s - pc->s0, 0.0, pc->length);
  if (!pc->arc) {
    *p = pc->p0 + ds * pc->dir;
    *tangent = pc->dir;
    return;
  }
  // arc (a helix when it climbs): the heading turns and the height changes
  // in proportion to the distance along it
  const double sign = pc->sweep > 0 ? 1.0 : -1.0;
  const double u = pc->length > 0.0 ? ds / pc->length : 0.0;
  const double ang = pc->a0 + u * pc->sweep;
  const double horizontal = pc->radius * std::fabs(pc->sweep);
  *p = Eigen::Vector3d(pc->centre.x() + pc->radius * std::cos(ang), pc->centre.y() + pc->radius * std::sin(ang),
                       pc->z0 + u * pc->dz);
  *tangent = Eigen::Vector3d(-sign * std::sin(ang) * horizontal, sign * std::cos(ang) * horizontal, pc->dz) /
             pc->length;
}

VehiclePose PathTrajectory::PoseAt(double t) const {
  VehiclePose pose;
  t = std::clamp(t, 0.0, duration_s_);
  if (opt_.type == PathOptions::Type::kStatic) {
    pose.C_gv = RotationFromYawPitch(opt_.static_heading_deg * kPi / 180.0, 0.0);
    return pose;
  }
  if (opt_.type == PathOptions::Type::kPosesFile) {
    auto it = std::upper_bound(timed_.begin(), timed_.end(), t,
                               [](double x, const std::pair<double, Eigen::Vector4d>& p) { return x < p.first; });
    if (it == timed_.end()) --it;
    if (it == timed_.begin()) ++it;
    const auto& a = *(it - 1);
    const auto& b = *it;
    const double f = (t - a.first) / (b.first - a.first);
    const Eigen::Vector4d q = a.second + f * (b.second - a.second);
    double dyaw = std::remainder(b.second[3] - a.second[3], 2.0 * kPi);
    pose.r_vg_ing = q.head<3>();
    pose.C_gv = RotationFromYawPitch(a.second[3] + f * dyaw, 0.0);
    return pose;
  }
  Eigen::Vector3d p, tan;
  const double s = ArcLengthAt(t);
  PointAt(s, &p, &tan);
  if (!weave_.empty()) {
    // the heading of the woven path: a central difference over +-1 cm of arc length
    // (one-sided at the ends)
    constexpr double kDs = 0.01;
    const double s_lo = std::max(0.0, s - kDs), s_hi = std::min(length_m_, s + kDs);
    p = WovenPointAt(s);
    if (s_hi > s_lo) tan = (WovenPointAt(s_hi) - WovenPointAt(s_lo)).normalized();
  }
  pose.r_vg_ing = p;
  const double yaw = std::atan2(tan.y(), tan.x());
  const double pitch = std::atan2(tan.z(), tan.head<2>().norm());
  pose.C_gv = RotationFromYawPitch(yaw, pitch);
  return pose;
}

Eigen::Vector3d PathTrajectory::VelocityIng(double t) const {
  constexpr double h = 1e-3;
  return (PoseAt(t + h).r_vg_ing - PoseAt(t - h).r_vg_ing) / (2.0 * h);
}

Eigen::Vector3d AntennaOnPath::PositionIng(double t) const {
  const VehiclePose p = path_->PoseAt(t);
  return p.r_vg_ing + p.C_gv * r_rv_inv_;
}

Eigen::Vector3d AntennaOnPath::PositionEcef(const gnss::GpsTime& t) const {
  return frame_.EcefFromEnu(PositionIng(t - t0_));
}

Eigen::Vector3d AntennaOnPath::VelocityEcef(const gnss::GpsTime& t) const {
  constexpr double h = 1e-3;
  const double ts = t - t0_;
  return frame_.C_ge().transpose() * (PositionIng(ts + h) - PositionIng(ts - h)) / (2.0 * h);
}

bool AntennaOnPath::AttitudeEcef(const gnss::GpsTime& t, Eigen::Matrix3d* C_ea) const {
  *C_ea = frame_.C_ge().transpose() * path_->PoseAt(t - t0_).C_gv;
  return true;
}

}  // namespace gvo::sim
