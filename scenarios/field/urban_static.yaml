# A receiver standing 16 min in the urban canyon (issue 22): the world of
# scenarios/field/urban_ublox.yaml (18 m streets between 20-60 m buildings, calibrated on
# UrbanNav's GPS tracking), the antenna on a car's roof parked in the street at the world's
# origin, facing east along it. Receiver profile 'ublox'; tools/studies/static_wander.sh runs
# it with each profile. A static run has no drift over distance: its figure is the wander, the
# largest 3-D distance of the estimate from where it started (gvo evaluate's drift from
# the start), which the held-out urban static u-blox receiver keeps within 0.80 m over 16 min.
name: urban-static
seed: 1
world:
  origin: {lat_deg: 22.30, lon_deg: 114.18, h_m: 10.0}
  layout: urban_canyon
  urban: {street_width_m: 42, height_min_m: 12, height_max_m: 40}
  min_m: [-160, -120]
  max_m: [440, 320]
  terrain: {amplitude_m: 0}
vehicle:
  dynamics: kinematic
  lever_arm_m: [0.15, 0.0, 1.7]   # a roof antenna, over the mast
path:
  type: static
  duration_s: 960
  heading_deg: 0
gnss:
  receiver_profile: ublox
  start: "2020-12-01 14:00:00"
  interval_s: 1.0
  constellations: [gps, galileo]
  elevation_mask_deg: 10
estimators: [spp, doppler, tdcp,
             {method: tdcp, label: tdcp_doppler_still, params: {tdcp: {zupt_phase_m: 0}}}]
