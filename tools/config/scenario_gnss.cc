#include "tools/config/scenario_gnss.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "sensors/common/error.h"
#include "sensors/common/rng.h"
#include "sensors/gnss/emulator/receiver_profile.h"

namespace gvo::tools {

namespace {

gnss::GpsTime ParseStart(StrictMap& m, const std::string& key, const gnss::GpsTime& def) {
  std::string s;
  m.Read(key, &s);
  if (s.empty()) return def;
  gnss::Calendar c;
  char tail = 0;
  const int n = std::sscanf(s.c_str(), "%d-%d-%d %d:%d:%lf%c", &c.year, &c.month, &c.day, &c.hour, &c.minute,
                            &c.second, &tail);
  auto days_in_month = [](int y, int mo) {
    static const int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    return mo == 2 && leap ? 29 : kDays[mo - 1];
  };
  if (n != 6 || c.year < 1990 || c.year > 2100 || c.month < 1 || c.month > 12 || c.day < 1 ||
      c.day > days_in_month(c.year, c.month) || c.hour < 0 || c.hour > 23 || c.minute < 0 || c.minute > 59 ||
      !(c.second >= 0 && c.second < 60))
    throw InputError(m.Error(key, "expected a GPS time 'YYYY-MM-DD hh:mm:ss' between 1990 and 2100, got '" + s + "'"));
  return gnss::GpsTime::FromCalendar(c);
}

void ReadSwitch(StrictMap& m, gnss::ErrorSwitch* s) {
  m.Read("enabled", &s->enabled);
  m.Read("scale", &s->scale);
}

// A `truth` key: one of names, stored as the enum of that index.
template <typename E>
void ReadTruth(StrictMap& m, const std::vector<std::string>& names, E* v) {
  std::string name;
  m.ReadEnum("truth", &name, names);
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) *v = static_cast<E>(i);
}

void ParseErrors(StrictMap m, gnss::EmulatorOptions* o) {
  bool all = true;
  m.Read("all_enabled", &all);
  if (!all) o->DisableAllErrors();
  {
    StrictMap e = m.Map("receiver_clock");
    ReadSwitch(e, &o->receiver_clock);
    {  // before h0, hm2 and millisecond_jumps, which override the class's values
      std::string name;
      e.ReadEnum("class", &name, gnss::ClockClassNames());
      gnss::ClockClass c;
      if (gnss::ClockClassFromName(name, &c)) o->clock.SetClockClass(c);
    }
    e.Read("h0", &o->clock.h0);
    e.Read("hm2", &o->clock.hm2);
    e.Read("initial_bias_max_s", &o->clock.initial_bias_max_s);
    e.Read("initial_drift_sigma", &o->clock.initial_drift_sigma);
    e.Read("millisecond_jumps", &o->clock.millisecond_jumps);
    e.Read("steering_time_constant_s", &o->clock.steering_time_constant_s);
    e.Finish();
  }
  {
    StrictMap e = m.Map("orbit");
    ReadSwitch(e, &o->orbit);
    e.Read("radial_sigma_m", &o->orbit_radial_sigma_m);
    e.Read("along_sigma_m", &o->orbit_along_sigma_m);
    e.Read("cross_sigma_m", &o->orbit_cross_sigma_m);
    ReadTruth(e, gnss::OrbitTruthNames(), &o->orbit_truth);
    e.Finish();
  }
  {
    StrictMap e = m.Map("satellite_clock");
    ReadSwitch(e, &o->satellite_clock);
    e.Read("sigma_m", &o->sat_clock_sigma_m);
    e.Finish();
  }
  {
    StrictMap e = m.Map("troposphere");
    ReadSwitch(e, &o->troposphere);
    e.Read("wet_residual_sigma_m", &o->tropo_wet_residual_sigma_m);
    ReadTruth(e, gnss::TropoTruthNames(), &o->tropo_truth);
    e.Read("relative_humidity", &o->tropo_relative_humidity);
    e.Finish();
  }
  {
    StrictMap e = m.Map("ionosphere");
    ReadSwitch(e, &o->ionosphere);
    e.Read("residual_fraction", &o->iono_residual_fraction);
    e.Read("residual_sat_fraction", &o->iono_residual_sat_fraction);
    ReadTruth(e, gnss::IonoTruthNames(), &o->iono_truth);
    gnss::TecFieldOptions& f = o->tec_field;
    e.Read("vtec_day_tecu", &f.vtec_day_tecu);
    e.Read("vtec_night_tecu", &f.vtec_night_tecu);
    e.Read("peak_local_time_h", &f.peak_local_time_h);
    double shell_km = f.shell_height_m / 1000.0;
    e.Read("shell_height_km", &shell_km);
    f.shell_height_m = shell_km * 1000.0;
    e.Read("tid_fraction", &f.tid_fraction);
    e.Finish();
  }
  {
    StrictMap e = m.Map("multipath");
    ReadSwitch(e, &o->multipath);
    e.Read("code_sigma_m", &o->mp_code_sigma_m);
    e.Read("phase_alpha", &o->mp_phase_alpha);
    e.Read("elevation_scale_deg", &o->mp_elevation_scale_deg);
    e.Read("reflector_height_m", &o->mp_reflector_height_m);
    e.Read("wall_alpha", &o->mp_wall_alpha);
    e.Read("body_alpha", &o->mp_body_alpha);
    e.Read("body_distance_m", &o->mp_body_distance_m);
    e.Read("speed_ref_mps", &o->mp_speed_ref_mps);
    e.Read("period_min_s", &o->mp_period_min_s);
    e.Read("period_max_s", &o->mp_period_max_s);
    e.Finish();
  }
  {
    StrictMap e = m.Map("noise");
    ReadSwitch(e, &o->noise);
    e.Read("cn0_zenith_dbhz", &o->cn0_zenith_dbhz);
    e.Read("cn0_horizon_dbhz", &o->cn0_horizon_dbhz);
    e.Read("cn0_sigma_db", &o->cn0_sigma_db);
    e.Read("dll_bandwidth_hz", &o->dll_bandwidth_hz);
    e.Read("correlator_spacing_chips", &o->correlator_spacing_chips);
    e.Read("pll_bandwidth_hz", &o->pll_bandwidth_hz);
    e.Read("fll_bandwidth_hz", &o->fll_bandwidth_hz);
    e.Read("integration_time_s", &o->integration_time_s);
    e.Finish();
  }
  {
    StrictMap e = m.Map("cycle_slips");
    ReadSwitch(e, &o->cycle_slips);
    e.Read("per_hour", &o->slips_per_hour);
    e.Read("weak_cn0_dbhz", &o->weak_cn0_dbhz);
    e.Read("min_cn0_dbhz", &o->min_cn0_dbhz);
    e.Finish();
  }
  m.Finish();
}

// tracking: the receiver's loop and lock model (types; the ranges: TrackingOptions::Check).
void ReadTracking(StrictMap t, gnss::TrackingOptions* k_out) {
  gnss::TrackingOptions& k = *k_out;
  t.Read("enabled", &k.enabled);
  t.Read("fading_sigma_db", &k.fading_sigma_db);
  t.Read("fading_period_min_s", &k.fading_period_min_s);
  t.Read("fading_period_max_s", &k.fading_period_max_s);
  t.Read("fading_speed_ref_mps", &k.fading_speed_ref_mps);
  t.Read("fading_time_rate", &k.fading_time_rate);
  t.Read("motion_loss_db", &k.motion_loss_db);
  t.Read("motion_loss_speed_mps", &k.motion_loss_speed_mps);
  t.Read("motion_lock_loss_hz", &k.motion_lock_loss_hz);
  t.Read("clutter_ref_share", &k.clutter_ref_share);
  t.Read("lock_loss_max_hz", &k.lock_loss_max_hz);
  t.Read("lock_loss_cn0_dbhz", &k.lock_loss_cn0_dbhz);
  t.Read("lock_loss_width_db", &k.lock_loss_width_db);
  t.Read("reacquire_min_s", &k.reacquire_min_s);
  t.Read("reacquire_mean_s", &k.reacquire_mean_s);
  t.Read("phase_min_cn0_dbhz", &k.phase_min_cn0_dbhz);
  t.Read("pull_in_sigma_mps", &k.pull_in_sigma_mps);
  t.Read("pull_in_tau_s", &k.pull_in_tau_s);
  t.Read("pull_in_settle_s", &k.pull_in_settle_s);
  t.Read("relock_share", &k.relock_share);
  t.Read("restart_lli_share", &k.restart_lli_share);
  t.Read("half_cycle", &k.half_cycle);
  t.Read("half_cycle_rate", &k.half_cycle_rate);
  t.Read("half_cycle_min_s", &k.half_cycle_min_s);
  t.Read("half_cycle_shift_probability", &k.half_cycle_shift_probability);
  t.Read("half_cycle_shift_lli", &k.half_cycle_shift_lli);
  t.Read("half_cycle_flag", &k.half_cycle_flag);
  t.Read("undetected_slip_rate", &k.undetected_slip_rate);
  t.Read("adr_reset_rate", &k.adr_reset_rate);
  t.Read("duty_cycle_off_share", &k.duty_cycle_off_share);
  t.Read("clock_jumps_per_hour", &k.clock_jumps_per_hour);
  t.Read("clock_jump_max_s", &k.clock_jump_max_s);
  t.Finish();

}

// occlusion.sectors and dropouts: the sky sectors and the scheduled dropouts.
void ReadSkyAndDropouts(StrictMap& m, Scenario* s) {
  gnss::EmulatorOptions& o = s->emulator;
  {
    StrictMap occ = m.Map("occlusion");
    YAML::Node sectors = occ.Node("sectors");
    if (sectors) {
      if (!sectors.IsSequence()) throw InputError(occ.Error("sectors", "expected a list of sectors"));
      int i = 0;
      for (const auto& sn : sectors) {
        StrictMap sm(sn, m.file(), occ.Path("sectors") + "[" + std::to_string(i++) + "]");
        gnss::SkySector sec;
        sm.Read("az_min_deg", &sec.az_min_deg, 0.0, 360.0);
        sm.Read("az_max_deg", &sec.az_max_deg, 0.0, 360.0);
        sm.Read("el_max_deg", &sec.el_max_deg, -5.0, 90.0);
        sm.Finish();
        s->sky_sectors.push_back(sec);
      }
    }
    occ.Finish();
  }
  {
    YAML::Node drops = m.Node("dropouts");
    if (drops) {
      if (!drops.IsSequence()) throw InputError(m.Error("dropouts", "expected a list of dropouts"));
      int i = 0;
      for (const auto& dn : drops) {
        StrictMap dm(dn, m.file(), m.Path("dropouts") + "[" + std::to_string(i++) + "]");
        gnss::Dropout d;
        dm.Read("start_s", &d.start_s);
        dm.Read("duration_s", &d.duration_s);
        dm.Read("keep", &d.keep);
        dm.Finish();
        o.dropouts.push_back(d);
      }
    }
  }
}

}  // namespace

void ParseGnss(StrictMap m, const std::string& base_dir, Scenario* s) {
  gnss::EmulatorOptions& o = s->emulator;
  s->start = ParseStart(m, "start", s->start);
  m.Read("nav_file", &s->nav_file);
  s->nav_file = ResolveScenarioPath(base_dir, s->nav_file);
  m.Read("tle_file", &s->tle_file);
  s->tle_file = ResolveScenarioPath(base_dir, s->tle_file);
  m.Read("interval_s", &o.interval_s);
  m.Read("elevation_mask_deg", &o.elevation_mask_deg);
  if (YAML::Node n = m.Node("constellations")) {
    if (!n.IsSequence() || n.size() == 0)
      throw InputError(m.Error("constellations", "expected a non-empty list of gps, galileo"));
    o.use_gps = o.use_galileo = false;
    for (const auto& e : n) {
      const std::string v = e.IsScalar() ? e.Scalar() : "";
      if (v == "gps") o.use_gps = true;
      else if (v == "galileo") o.use_galileo = true;
      else throw InputError(m.ErrorAt(e, m.Path("constellations"), "'" + v + "' is not one of: gps, galileo"));
    }
  }
  {
    std::string profile = "survey";
    m.ReadEnum("receiver_profile", &profile, gnss::ReceiverProfileNames());
    gnss::ApplyReceiverProfile(profile, &o);  // before the errors and tracking keys, which override it
    s->receiver_profile = profile;
  }
  ParseErrors(m.Map("errors"), &o);
  ReadTracking(m.Map("tracking"), &o.tracking);
  m.Read("phase_windup", &o.phase_windup);
  {
    StrictMap n = m.Map("nlos");
    n.Read("enabled", &o.nlos.enabled);
    n.Read("reflection_loss_db", &o.nlos.reflection_loss_db);
    n.Read("switch_keeps_lock", &o.nlos.switch_keeps_lock);
    n.Finish();
  }
  {
    StrictMap n = m.Map("cabin");
    n.Read("roof_loss_db", &o.cabin.roof_loss_db);
    n.Read("glass_loss_db", &o.cabin.glass_loss_db);
    n.Read("windshield_half_width_deg", &o.cabin.windshield_half_width_deg);
    n.Read("windshield_top_deg", &o.cabin.windshield_top_deg);
    n.Read("window_top_deg", &o.cabin.window_top_deg);
    n.Finish();
  }
  ReadSkyAndDropouts(m, s);
  {
    StrictMap sm = m.Map("seeds");
    std::vector<const char*> names(std::begin(gnss::kStreamNames), std::end(gnss::kStreamNames));
    names.insert(names.end(), std::begin(gnss::kTrackingStreamNames), std::end(gnss::kTrackingStreamNames));
    names.insert(names.end(), std::begin(gnss::kTruthStreamNames), std::end(gnss::kTruthStreamNames));
    for (const char* name : names) {
      const bool given = sm.Has(name);
      uint64_t v = 0;
      sm.Read(name, &v);  // also lists the name among the expected keys
      if (given) o.seeds.overrides[name] = v;
    }
    sm.Finish();
  }
  m.Finish();
  // the emulator's ranges (one statement each), reported at the key's line
  Checker check;
  o.Check(check);
  if (!check.ok()) m.Throw(check.first());
}

}  // namespace gvo::tools
