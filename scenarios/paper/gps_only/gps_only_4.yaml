# The paper's GPS-only experiment (PAPER.md): a drive of about 250 m at 1 m/s on the
# campus, GPS L1 only. Buildings and the sensor mast block the sky by ray casting.
name: gps_only_4
seed: 14
path:
  waypoints: [[0, 58], [75, 58], [75, 45], [5, 45], [5, 32], [70, 32], [70, 8]]
  speed_mps: 1.0
  start_wait_s: 5
gnss:
  start: "2020-12-01 17:30:00"
  constellations: [gps]
  elevation_mask_deg: 10
evaluation:
  segment_lengths_m: [25, 50, 250]
