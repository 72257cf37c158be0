# The default campus UGV drive (scenarios/default.yaml) with the 'phone' receiver
# profile (docs/scenario.md, gnss.receiver_profile). GPS and Galileo; gnss-stats scores GPS L1 (the default --system), as in
# the figures of MEASURED.md.
name: campus-phone
seed: 1
world:
  origin: {lat_deg: 43.782, lon_deg: -79.466, h_m: 150.0}
vehicle:
  lever_arm_m: [0.60, 0.0, 0.52]
path:
  type: waypoints
  waypoints: [[0, 0], [60, 0], [60, 40], [10, 40], [10, 10], [45, 10], [45, 33]]
  speed_mps: 1.0
  turn_radius_m: 3.0
  start_wait_s: 5
gnss:
  receiver_profile: phone
  cabin: {roof_loss_db: 0, glass_loss_db: 0}   # the phone on the UGV's deck, in the open: no cabin
  start: "2020-12-01 14:00:00"
  interval_s: 1.0
  constellations: [gps, galileo]
  elevation_mask_deg: 10
truth:
  rate_hz: 4
