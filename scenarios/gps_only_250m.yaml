# A 268 m GPS-only drive (one 250 m segment) at 1 m/s past buildings: 5 to 9 satellites in view (the
# paper's GPS-only experiment had a median of 7, min 4-5, max 9). The buildings
# are sky sectors on the exact kinematic path: the accuracy study of the TDCP
# estimator (tools/studies/accuracy_study_main.cc). The MuJoCo versions, with buildings
# that block the sky by ray casting, are scenarios/paper/gps_only/.
name: gps_only_250m
seed: 1
vehicle:
  dynamics: kinematic
path:
  waypoints: [[0, 0], [70, 0], [70, 50], [10, 50], [10, 15], [50, 15], [50, 35]]
  speed_mps: 1.0
  start_wait_s: 5
gnss:
  constellations: [gps]
  elevation_mask_deg: 10
  occlusion:
    sectors:
      - {az_min_deg: 200, az_max_deg: 320, el_max_deg: 40}   # a building to the west
      - {az_min_deg: 20, az_max_deg: 70, el_max_deg: 25}     # a lower one to the north-east
