# The campus UGV drive of scenarios/field/campus_phone.yaml on ramps: the exact path
# (kinematic) climbs and descends 10 to 14 % on every leg, pitch following the slope, under an
# open sky. A level-ground prior (tdcp.level_sigma_rad) costs most here: a slow vehicle's pitch
# is weakly observed, and a sustained grade is what the prior pulls against (docs/field.md,
# "A level-ground prior").
name: ramp-campus-phone
seed: 1
world:
  origin: {lat_deg: 43.782, lon_deg: -79.466, h_m: 150.0}
  layout: open   # the kinematic path does not follow the ground, so no buildings either
vehicle:
  lever_arm_m: [0.60, 0.0, 0.52]
  dynamics: kinematic
path:
  type: waypoints
  # every leg a sustained grade of 10 to 14 %
  waypoints: [[0, 0, 0], [60, 0, 6], [60, 40, 10], [10, 40, 3], [10, 10, 0], [45, 10, 5], [45, 33, 8]]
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
