# The default scenario with RTKLIB beside our estimators: a 232 m drive at 1 m/s on the UTIAS
# campus (about four minutes), GPS + Galileo, the default error budget. Every key not stated here
# keeps its default (see docs/scenario.md).
# Its own-estimator entry runs rnx2rtkp (Debian rtklib) on the dataset's RINEX (docs/own_estimator.md).
name: default-rtklib
seed: 1
world:
  origin: {lat_deg: 43.782, lon_deg: -79.466, h_m: 150.0}
vehicle:
  lever_arm_m: [0.60, 0.0, 0.52]     # r_rv_inv: antenna relative to the vehicle centre
path:
  type: waypoints
  waypoints: [[0, 0], [60, 0], [60, 40], [10, 40], [10, 10], [45, 10], [45, 33]]
  speed_mps: 1.0
  turn_radius_m: 3.0
  start_wait_s: 5
gnss:
  start: "2020-12-01 14:00:00"       # GPS time
  interval_s: 1.0
  constellations: [gps, galileo]
  elevation_mask_deg: 10
truth:
  rate_hz: 4
estimators:
  - spp
  - doppler
  - tdcp
  - label: rtklib_spp
    command: [rnx2rtkp, -k, "{scenario_dir}/rtklib_spp.conf", -m, "{params.elevation_mask_deg}",
              -o, "{out}/solution.pos", "{dataset}/gnss/obs.rnx", "{dataset}/gnss/nav.rnx"]
    output: {file: solution.pos, format: rtklib_pos, point: antenna}
    params: {elevation_mask_deg: 10}
    timeout_s: 120
