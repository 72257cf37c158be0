# The campus UGV drive of scenarios/field/campus_phone.yaml on hilly ground: the terrain's
# smooth hills reach +-1 m instead of +-0.25 m (slopes bounded by 12.6 % instead of 3.1 %; along
# this drive the truth's grades reach 8 %, 5 % at the 95th percentile), which the MuJoCo
# vehicle drives over. The level-ground prior (tdcp.level_sigma_rad) is checked here:
# it helps on the level drives of scenarios/field and must not be judged on them alone
# (docs/field.md, "A level-ground prior").
name: hilly-campus-phone
seed: 1
world:
  origin: {lat_deg: 43.782, lon_deg: -79.466, h_m: 150.0}
  # |h| <= 1 m over a 60 m wavelength: slopes <= 1.2 x 2 pi x 1 / 60 = 12.6 % (sim/mjcf_world.cc)
  terrain: {amplitude_m: 1.0, wavelength_m: 60}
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
