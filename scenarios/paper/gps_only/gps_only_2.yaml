# The paper's GPS-only experiment (PAPER.md): a drive of about 250 m at 1 m/s on the
# campus, GPS L1 only. Buildings and the sensor mast block the sky by ray casting.
name: gps_only_2
seed: 12
path:
  waypoints: [[-2, 0], [-2, 58], [45, 58], [45, 5], [5, 5], [5, 45], [28, 45]]
  speed_mps: 1.0
  start_wait_s: 5
gnss:
  start: "2020-12-01 15:10:00"
  constellations: [gps]
  elevation_mask_deg: 10
evaluation:
  segment_lengths_m: [25, 50, 250]
