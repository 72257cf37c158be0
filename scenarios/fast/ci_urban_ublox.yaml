# CI suite: a 3 min car drive in the urban canyon (18 m streets, 20-60 m buildings) with the
# ublox receiver profile, stops (one of 30 s) and a U-turn (scenarios/field/urban_ublox.yaml, cut short), GPS + Galileo (kinematic; the buildings block
# and reflect the sky). Gates just above the figures measured when they were set (docs/ci.md).
name: ci_urban_ublox
seed: 102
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
  lever_arm_m: [0.15, 0.0, 1.7]
path:
  type: waypoints
  waypoints: [[-100, 0], [-12, 0], [140, 0], [140, 88], [140, 200], [230, 200], [370, 195],
              [390, 195], [390, 205], [370, 205], [280, 205]]
  speed_mps: 8.0
  accel_mps2: 2.0
  max_lateral_accel_mps2: 1.5
  turn_radius_m: 18.0
  weave: {rms_m: 0.17, components: 6}
  start_wait_s: 5
  end_wait_s: 5
  stops:
    - {waypoint: 1, wait_s: 10}
    - {waypoint: 5, wait_s: 30}
gnss:
  receiver_profile: ublox
  start: "2020-12-01 14:00:00"
  constellations: [gps, galileo]
evaluation:
  segment_lengths_m: [50]
estimators: [doppler, tdcp]
gates:
  tdcp: {drift_50m_mean_m: 3.23, drift_50m_max_m: 7.9}
  doppler: {drift_50m_mean_m: 5.57}
