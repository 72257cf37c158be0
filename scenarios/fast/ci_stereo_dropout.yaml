# CI suite: a 35 m rendered stereo drive through a 10 s full GPS dropout across a corner,
# GPS L1 only; VO and TDCP+VO (loose and tight) on the pairs in memory (camera.in_memory).
# Gates just above the figures measured when they were set (docs/ci.md).
name: ci_stereo_dropout
seed: 103
path:
  waypoints: [[0, 0], [20, 0], [20, 15]]
  speed_mps: 1.0
  start_wait_s: 2
gnss:
  start: "2020-12-03 14:00:00"
  constellations: [gps]
  dropouts:
    - {start_s: 16, duration_s: 10, keep: 0}
camera:
  enabled: true
  in_memory: true
evaluation:
  segment_lengths_m: [10]
  segment_spacing_m: 5
estimators: [tdcp, vo, tdcp+vo, tdcp+vo_tight]
gates:
  tdcp: {final_drift_m: 3.2}
  vo: {drift_10m_mean_m: 0.045}
  # reset with the phase standstill test as the default (docs/ci.md): 0.0941 m on this seed,
  # where the Doppler test alone gave 0.0475 m; over seeds 1-10 0.124 m with it, 0.127 m without
  tdcp+vo: {final_drift_m: 0.12}
  tdcp+vo_tight: {final_drift_m: 0.1}
