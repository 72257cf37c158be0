# dataset/: the DATASET folder on disk (truth.csv, meta.yaml) and stereo image folders.
gvo_add_library(gvo_dataset
  SOURCES dataset.cc stereo_folder.cc kitti_export.cc image_dither.cc
  DEPS gvo_io gvo_estimator gvo_camera ${OpenCV_LIBS})
target_include_directories(gvo_dataset SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
