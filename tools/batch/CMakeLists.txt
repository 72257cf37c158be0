# batch/: jobs and their runners (pool, GNU parallel, Slurm), sweeps, Monte Carlo
# statistics and the regression gate.
gvo_add_library(gvo_batch
  SOURCES jobs.cc runner.cc sweep.cc compare.cc mc_stats.cc
  DEPS gvo_pipeline nlohmann_json::nlohmann_json)
