# gvo tune: the TDCP estimator on the simulated field drives with the 'ublox' receiver profile,
# the profile that matches the UrbanNav M8T log (docs/tune.md). The real log is never seen here;
# docs/tune.md gives the commands that score best_params.yaml on it afterwards.
scenarios: [../../scenarios/field/campus_ublox.yaml, ../../scenarios/field/urban_ublox.yaml]
train_seeds: [1, 2, 3, 4, 5, 6, 7, 8]
heldout_seeds: [101, 102, 103, 104, 105]
method: tdcp
objective: {length_m: 50, worst_weight: 0.2}   # mean 50 m drift (%) + 0.2 x the worst section (%)
search:
  methods: [coordinate, random, grid]
  budget: 64
  seed: 1
  sensitivity_points: 7
parameters:
  - {key: tdcp.tdcp_sigma_m, range: [0.005, 0.2], log: true}
  - {key: tdcp.robust_k, range: [0.5, 8], log: true}
  - {key: tdcp.window_s, range: [3, 30], integer: true}
  - {name: nhc_sigma_mps, keys: [tdcp.nhc_sigma_y_mps, tdcp.nhc_sigma_z_mps], range: [0.005, 1], log: true}
  - {name: qc_along, key: 'tdcp.qc[0]', range: [0.01, 10], log: true}
  - {name: qc_yaw, key: 'tdcp.qc[5]', range: [0.001, 1], log: true}
  - {key: tdcp.doppler_sigma_mps, range: [0.05, 2], log: true}
