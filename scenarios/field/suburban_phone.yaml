# The urban car drive (scenarios/field/urban_phone.yaml: the same route, speeds and stops) in a
# suburb: the urban_canyon grid with 36 m from facade to facade and houses 5-12 m tall. The
# phone profile's calibration log is a phone in a car in a suburb (shared/MEASURED.md; its eight
# published statistics are scenarios/data/phone_drive_measured_stats.json, for gvo gnss-compare
# --real); this is that setting.
# Receiver profile 'phone' (gnss.receiver_profile).
name: suburban-phone
seed: 1
world:
  origin: {lat_deg: 22.30, lon_deg: 114.18, h_m: 10.0}
  layout: urban_canyon
  urban: {street_width_m: 36, height_min_m: 5, height_max_m: 12}
  min_m: [-160, -120]
  max_m: [440, 320]
  terrain: {amplitude_m: 0}
vehicle:
  dynamics: kinematic
  lever_arm_m: [1.0, 0.3, 1.1]   # the phone on the dashboard, towards the passenger side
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
  receiver_profile: phone
  start: "2020-12-01 14:00:00"
  interval_s: 1.0
  constellations: [gps, galileo]
  elevation_mask_deg: 10
truth:
  rate_hz: 4
