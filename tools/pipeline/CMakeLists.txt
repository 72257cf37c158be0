# pipeline/: the estimators on a DATASET (`gvo estimate`) and a scenario end to end (`gvo run`).
gvo_add_library(gvo_pipeline
  SOURCES estimate.cc estimate_vo.cc estimate_dataset.cc external.cc run.cc
  DEPS gvo_simulate gvo_eval gvo_vo gvo_estimator nlohmann_json::nlohmann_json)
