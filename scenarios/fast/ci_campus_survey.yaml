# CI suite (scenarios/fast, run by ctest through `gvo run`): a 100 m campus UGV drive, GPS +
# Galileo, the survey receiver. The gates sit just above the figures measured when they were
# set (docs/ci.md): a change that makes an estimator worse fails the suite.
name: ci_campus_survey
seed: 101
path:
  waypoints: [[0, 0], [50, 0], [50, 30], [30, 30]]
  speed_mps: 1.0
  start_wait_s: 3
gnss:
  start: "2020-12-01 14:00:00"
  constellations: [gps, galileo]
evaluation:
  segment_lengths_m: [25, 50]
estimators: [spp, doppler, tdcp]
gates:
  # tdcp reset with the phase standstill test as the default (docs/ci.md): 0.0350, 0.0587,
  # 0.1194 m on this seed; over seeds 1-32 the final drift is 0.115 m with it, 0.117 m without
  tdcp: {drift_25m_mean_m: 0.044, drift_50m_mean_m: 0.074, final_drift_m: 0.15, vehicle_drift_50m_mean_m: 0.07}
  doppler: {drift_50m_mean_m: 0.64}
  spp: {ape_rmse_m: 2.1}
