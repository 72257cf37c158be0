# One hour of 1 Hz observations from a 3.6 km drive at 1 m/s (laps of a 200 m x 180 m
# block): the input of the speed figures (gvo estimate's timing report, tdcp_benchmark).
# The exact kinematic path: the block is larger than the campus world.
name: one_hour_drive
seed: 3
vehicle:
  dynamics: kinematic
path:
  waypoints: [[0, 0], [200, 0], [200, 180], [0, 180], [0, 0], [200, 0], [200, 180], [0, 180], [0, 0], [200, 0], [200, 180], [0, 180], [0, 0], [200, 0], [200, 180], [0, 180], [0, 0], [200, 0], [200, 180]]
  speed_mps: 1.0
  start_wait_s: 5
  end_wait_s: 199
