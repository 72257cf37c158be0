# gnss_quality/: a receiver's tracking and phase quality (gnss-stats), simulated runs
# against a real log (gnss-compare), and the TDCP error budget.
gvo_add_library(gvo_gnss_quality
  SOURCES gnss_stats.cc gnss_stats_types.cc gnss_stats_inputs.cc
          gnss_stats_tracking.cc gnss_stats_dd.cc gnss_stats_motion.cc
          gnss_stats_json.cc gnss_stats_markdown.cc gnss_stats_plots.cc
          gnss_compare.cc error_budget.cc
  DEPS gvo_eval gvo_simulate gvo_estimator gvo_dataset nlohmann_json::nlohmann_json)
