# The paper's estimator (paper_published.yaml) with the phase model of its released front end
# (utiasASRL/cpo): the satellites at the receiver's time tag, without light time or Earth
# rotation, and no satellite clock change on the phase difference. docs/field.md, "The
# published implementation's simplifications".
tdcp:
  window_s: 10
  robust: dcs
  robust_k: 2
  tdcp_sigma_m: 0.0316
  ionosphere: false
  qc: [0.5, 0.01, 0.1, 0.01, 0.01, 1.0]
  nhc_sigma_y_mps: 0.1
  nhc_sigma_z_mps: 0.1
  nhc_sigma_roll_radps: 0.1
  nhc_sigma_pitch_radps: 0.1
  doppler_sigma_mps: 0
  zupt_speed_mps: 0
  cn0_ref_dbhz: 0
  prescreen_sigma: 0
  max_iterations: 5
  satellite_clock_drift: false
  light_time: false
systems: {galileo: false, beidou: false}
