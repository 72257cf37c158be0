# CI suite: a u-blox receiver standing 8 min on a car's roof in the urban canyon
# (scenarios/field/urban_static.yaml, cut short), TDCP with the default standstill tests and
# with the Doppler test alone (tdcp_doppler_still). The gates sit just above the wander measured when
# they were set (docs/ci.md).
name: ci_urban_static
seed: 103
world:
  origin: {lat_deg: 22.30, lon_deg: 114.18, h_m: 10.0}
  layout: urban_canyon
  urban: {street_width_m: 42, height_min_m: 12, height_max_m: 40}
  min_m: [-160, -120]
  max_m: [440, 320]
  terrain: {amplitude_m: 0}
vehicle:
  dynamics: kinematic
  lever_arm_m: [0.15, 0.0, 1.7]
path:
  type: static
  duration_s: 480
gnss:
  receiver_profile: ublox
  start: "2020-12-01 14:00:00"
  constellations: [gps, galileo]
estimators: [doppler, tdcp,
             {method: tdcp, label: tdcp_doppler_still, params: {tdcp: {zupt_phase_m: 0}}}]
gates:
  # measured when set, times 1.25 (docs/ci.md): tdcp 0.093 m (the default, with the phase
  # standstill test, zupt_phase_m 0.05); with the Doppler standstill test alone
  # (tdcp_doppler_still, zupt_phase_m 0) 0.656 m; doppler 6.41 m
  tdcp: {drift_from_start_max_m: 0.12}
  tdcp_doppler_still: {drift_from_start_max_m: 0.82}
  doppler: {drift_from_start_max_m: 8.1}
