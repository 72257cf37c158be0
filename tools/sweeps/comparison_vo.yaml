# gvo tune: the stereo VO on the paper's comparison drives (docs/tune.md).
# Each dataset is rendered once into the cache (the scenario's camera: 512x384 at 16 Hz, about
# 2900 pairs and 400 MB of PNG a drive; put --cache on a scratch disk) and VO runs on its PNGs
# as `gvo estimate --dataset D --method vo`, scored as `gvo run` scores vo (50 m sections from
# 10 m into the drive, each aligned over the 10 m before it). Three drives tuned at seed 1,
# reported on the same drives at seeds 101 and 102 (other noise, other world textures).
scenarios:
  - ../../scenarios/paper/comparison/comparison_1.yaml
  - ../../scenarios/paper/comparison/comparison_2.yaml
  - ../../scenarios/paper/comparison/comparison_3.yaml
train_seeds: [1]
heldout_seeds: [101, 102]
method: vo
objective: {length_m: 50, worst_weight: 0.2}   # mean 50 m drift (%) + 0.2 x the worst section (%)
search:
  methods: [coordinate]   # compass search: the base and one round of its 12 steps (a VO run is
  budget: 13              # ~100 s with two at once on 2 cores: 13 x 3 train + 2 x 6 held-out ~ 45 min)
  sensitivity_points: 0   # no curves: each point is 3 VO runs
parameters:
  - {key: vo.frontend.max_features, range: [100, 500], integer: true}   # corners kept per frame
  - {key: vo.ransac_threshold_px, range: [0.5, 4], log: true}           # RANSAC PnP inlier threshold
  - {key: vo.window_keyframes, range: [3, 16], integer: true}           # bundle adjustment window
  - {key: vo.sigma_px, range: [0.2, 2], log: true}                      # stereo pixel sigma (DCS in sigmas)
  - {key: vo.keyframe_distance_m, range: [0.1, 1.5], log: true}         # keyframe spacing
  - {name: qc_roll_pitch, keys: ['vo.qc[3]', 'vo.qc[4]'], range: [0.005, 0.5], log: true}   # WNOA Qc
