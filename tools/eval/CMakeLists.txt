# eval/: `gvo evaluate` as a library (truth, estimate folders, metrics, reports),
# PNG plots, scenario gates and the paper's report.
gvo_add_library(gvo_eval
  SOURCES timed_point.cc distribution.cc side_by_side.cc truth.cc estimate_folder.cc trajectory_file.cc metrics.cc report.cc evaluate.cc plot.cc gates.cc paper_report.cc
  DEPS gvo_dataset gvo_io gvo_estimator gvo_gnss gvo_common nlohmann_json::nlohmann_json)
target_link_libraries(gvo_eval PRIVATE gvo_build_info)
