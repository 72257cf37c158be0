# tune/: the search over estimator parameters on simulated scenarios.
gvo_add_library(gvo_tune
  SOURCES space.cc evaluators.cc score_journal.cc search.cc tune.cc report.cc
  DEPS gvo_batch gvo_pipeline)
