# The paper's estimator as published (PAPER.md; the shipped config of utiasASRL/cpo), for
# `gvo estimate --params`: DCS at k = 2, tdcp_cov 0.001 m^2, the ionosphere omitted, the
# shipped WNOA Qc and nonholonomic variances 0.01, no Doppler factors (beyond the paper), no
# standstill factors, no C/N0 weighting, no screening, 5 Dogleg iterations. The phase model
# stays exact; paper_released_code.yaml adds the released code's two simplifications.
# docs/field.md, "The published implementation's simplifications".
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
systems: {galileo: false, beidou: false}
