# simulate/: a scenario through MuJoCo, the GNSS emulator and the stereo renderer into a DATASET.
gvo_add_library(gvo_simulate
  SOURCES simulate.cc stereo_pipeline.cc
  DEPS gvo_config gvo_dataset gvo_sim gvo_camera gvo_gnss gvo_common)
target_link_libraries(gvo_simulate PRIVATE gvo_build_info)
