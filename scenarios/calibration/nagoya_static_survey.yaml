# The survey profile's counterpart of the shared Nagoya log (matrtklib_nagoya_20240624_mosaicx5_static):
# a static antenna in the open at the rover's point, 5 min at 1 Hz, GPS + Galileo. Not an odometry
# scenario (it does not move): simulate it and score it with gvo gnss-stats, then set it beside the
# real log's statistics with gvo gnss-compare (docs/scenario.md, gnss.receiver_profile).
name: nagoya-static-survey
seed: 1
world:
  origin: {lat_deg: 35.13469901, lon_deg: 136.97757549, h_m: 104.86}
  terrain: {amplitude_m: 0}
vehicle:
  dynamics: kinematic
path:
  type: static
  duration_s: 300
gnss:
  start: "2024-06-24 03:00:00"
  interval_s: 1.0
  constellations: [gps, galileo]
  elevation_mask_deg: 10
