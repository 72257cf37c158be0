# A car drive through the urban_canyon world (docs/scenario.md, world.layout): 18 m streets
# between 20-60 m buildings, at up to 8 m/s with stops before intersections, a 30 s standstill,
# a U-turn, curve speeds under 1.5 m/s^2 of lateral acceleration and lane keeping (path.stops,
# path.max_lateral_accel_mps2, path.weave; kinematic dynamics, the world's buildings still block
# and reflect the sky: world.kinematic_occlusion). The route is calibrated on UrbanNav's with gvo
# gnss-stats (standing 32 % of the epoch pairs against 35 %, speed while moving median 8.0 m/s
# against 6.6, turn rate median 1.05 deg/s against 1.14, 14 % at 10 deg/s or more against 12 %).
# Receiver profile 'ublox' (gnss.receiver_profile).
# Hong Kong, the UrbanNav setting; gnss-stats scores GPS L1 (the default --system).
# With RTKLIB beside our estimators (docs/own_estimator.md).
name: urban-ublox-rtklib
seed: 1
world:
  origin: {lat_deg: 22.30, lon_deg: 114.18, h_m: 10.0}
  layout: urban_canyon
  # calibrated on UrbanNav's GPS tracking: 6.1 satellites above 15 deg per epoch against its 5.9,
  # 2.5 DDs per epoch pair against 2.7 (docs/scenario.md, gnss.receiver_profile)
  urban: {street_width_m: 42, height_min_m: 12, height_max_m: 40}
  min_m: [-160, -120]
  max_m: [440, 320]
  terrain: {amplitude_m: 0}
vehicle:
  dynamics: kinematic
  lever_arm_m: [0.15, 0.0, 1.7]   # a roof antenna, over the mast
path:
  type: waypoints
  waypoints: [[-100, 0], [-12, 0], [140, 0], [140, 88], [140, 200], [230, 200], [370, 195],
              [390, 195], [390, 205], [370, 205], [280, 205], [280, 112], [280, 100], [-100, 100]]
  speed_mps: 8.0
  accel_mps2: 2.0
  max_lateral_accel_mps2: 1.5
  turn_radius_m: 18.0
  weave: {rms_m: 0.17, components: 6}
  start_wait_s: 15
  end_wait_s: 15
  stops:
    - {waypoint: 1, wait_s: 10}
    - {waypoint: 3, wait_s: 12}
    - {waypoint: 5, wait_s: 30}
    - {waypoint: 11, wait_s: 10}
gnss:
  receiver_profile: ublox
  start: "2020-12-01 14:00:00"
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
