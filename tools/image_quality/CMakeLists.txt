# image_quality/: the image statistics of a stereo folder (gvo image-stats), simulated or real.
find_package(OpenCV REQUIRED COMPONENTS core imgproc video features2d)
gvo_add_library(gvo_image_quality
  SOURCES image_stats.cc image_stats_report.cc image_compare.cc
  DEPS gvo_eval gvo_dataset gvo_vo ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
