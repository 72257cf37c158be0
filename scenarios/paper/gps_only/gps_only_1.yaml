# The paper's GPS-only experiment (PAPER.md): a drive of about 250 m at 1 m/s on the
# campus, GPS L1 only. Buildings and the sensor mast block the sky by ray casting.
name: gps_only_1
seed: 11
path:
  waypoints: [[0, 0], [70, 0], [70, 50], [10, 50], [10, 15], [50, 15], [50, 35]]
  speed_mps: 1.0
  start_wait_s: 5
gnss:
  start: "2020-12-01 14:00:00"
  constellations: [gps]
  elevation_mask_deg: 10
evaluation:
  segment_lengths_m: [25, 50, 250]
