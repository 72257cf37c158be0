# The paper's GPS-only experiment (PAPER.md): a drive of about 250 m at 1 m/s on the
# campus, GPS L1 only. Buildings and the sensor mast block the sky by ray casting.
name: gps_only_3
seed: 13
path:
  waypoints: [[20, -10], [76, -10], [76, 55], [60, 55], [60, 0], [35, 0], [35, 42]]
  speed_mps: 1.0
  start_wait_s: 5
gnss:
  start: "2020-12-01 16:20:00"
  constellations: [gps]
  elevation_mask_deg: 10
evaluation:
  segment_lengths_m: [25, 50, 250]
