# A KITTI-like country road (issue 21): a car at 11 m/s along a winding road, bends of 98, 90
# and 80 degrees at a 30 m radius (the shared KITTI clip, 51 pairs over 52 m, turns 98 degrees
# at about 21 m by its poses; 21 m here made the flow statistics worse), with the kitti camera
# (1241x376, 81.6 deg, 0.537 m, 10 Hz) 1.655 m above the road: the kinematic vehicle origin is
# on the ground, and the road's top 1.0 cm above it. world.layout road: a two-lane road with its
# markings, uncut grass on 8 m of each verge, a forest edge 30 m beyond the edges, a single tree
# per 100 m a side, delineator posts, a guardrail, parked cars and oncoming traffic
# (docs/scenario.md, world.scene).
name: kitti_road
seed: 211
world:
  layout: road
  min_m: [-40, -40]
  max_m: [150, 175]
vehicle:
  dynamics: kinematic
  camera_position_m: [1.0, 0.27, 1.665]
path:
  waypoints: [[0, 0], [45, 0], [34.57, 74.27], [103.9, 84.0], [105.6, 134.0]]
  speed_mps: 11.0
  accel_mps2: 3.0
  turn_radius_m: 30
  max_lateral_accel_mps2: 4.0
  start_wait_s: 0.5
  end_wait_s: 0.5
  weave: {rms_m: 0.15}
gnss:
  start: "2020-12-03 14:00:00"
  constellations: [gps]
camera:
  enabled: true
  profile: kitti
  in_memory: false
evaluation:
  segment_lengths_m: [10, 50]
  segment_spacing_m: 5
estimators: [vo]
