# CI suite: the campus UGV drive of ci_campus_survey with the ublox receiver profile (the
# profile calibrated on the UrbanNav u-blox M8T log). Gates just above the figures measured
# when they were set (docs/ci.md).
name: ci_campus_ublox
seed: 104
path:
  waypoints: [[0, 0], [50, 0], [50, 30], [30, 30]]
  speed_mps: 1.0
  start_wait_s: 3
gnss:
  receiver_profile: ublox
  start: "2020-12-01 14:00:00"
  constellations: [gps, galileo]
evaluation:
  segment_lengths_m: [25, 50]
estimators: [doppler, tdcp]
gates:
  tdcp: {drift_50m_mean_m: 0.60, final_drift_m: 1.64}
  doppler: {drift_50m_mean_m: 1.27}
